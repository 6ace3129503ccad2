//! Library cases of the verification report: elastic uniaxial strain against the closed
//! form of MODEL_SPEC §22.3 (c), and the basalt preset's uniaxial-stress strength at 1 1/s
//! against the paper's 450 MPa (`brittle_reports::verification::library_cases`).

use brittle_reports::verification;

#[test]
fn elastic_uniaxial_strain_and_basalt_strength() {
    verification::assert_all(&verification::library_cases());
}
