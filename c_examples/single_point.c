/*
 * single_point.c: drive one Tonge-Ramesh material point from C.
 *
 * Build (from the repository root, after `cargo build --release`):
 *   cc -std=c99 -Iinclude c_examples/single_point.c -Ltarget/release -ltonge_ramesh \
 *      -Wl,-rpath,$PWD/target/release -lm -o single_point
 * Run:
 *   ./single_point [preset] [axial_strain]       (defaults: basalt 0.001)
 *
 * It builds a material from a preset, prints its state layout, applies one increment of
 * uniaxial strain (F = diag(1 - e, 1, 1)) and prints the result as `key = value` lines.
 * Neither preset grows damage in uniaxial strain (MODEL_SPEC 23.3: the lateral confinement
 * closes the wing cracks), so it then ramps axial compression to ten times the strain with
 * the sides free to expand as in an elastic uniaxial-stress test (lateral stretch
 * 1 + nu0 e, nu0 the undamaged Poisson ratio), where the wings grow: it prints stress,
 * damage and temperature every tenth step. With the defaults (basalt, ramp to 1 %) the damage
 * grows from about 0.2 % strain and reaches 2.4e-3; `basalt 0.003` ramps to 3 % and fails near
 * 1.8 % (damage at the failure value 0.2895, MODEL_SPEC 23.3).
 */
#include "tonge_ramesh.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv) {
    const char *preset = argc > 1 ? argv[1] : "basalt";
    double strain = argc > 2 ? atof(argv[2]) : 1e-3;
    double props[64], f0[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, f1[9], stress[6];
    double *state, nu0;
    size_t ns, i, i_damage = 0, i_temperature = 0;
    TrMaterial *m = NULL;
    TrStepInfo info;
    char msg[256];
    int rc, k;

    if (tr_props_len() > 64) return 1;
    rc = tr_props_preset(preset, props, tr_props_len());
    if (rc != TR_OK) {
        fprintf(stderr, "preset `%s`: %s\n", preset, tr_status_str(rc));
        return 1;
    }
    rc = tr_material_new(props, tr_props_len(), &m, msg, sizeof msg);
    if (rc != TR_OK) {
        fprintf(stderr, "tr_material_new: %s: %s\n", tr_status_str(rc), msg);
        return 1;
    }
    ns = tr_material_state_len(m);
    state = calloc(ns ? ns : 1, sizeof *state);
    printf("material %s: %zu state slots\n", preset, ns);
    for (i = 0; i < ns; i++)
        printf("  state[%2zu] %-20s [%s]\n", i, tr_material_state_name(m, i),
               tr_material_state_unit(m, i));
    tr_material_state_index(m, "damage", &i_damage);
    tr_material_state_index(m, "temperature", &i_temperature);

    /* One increment of uniaxial strain, 0.1 microseconds long. */
    tr_material_state_init(m, state, ns);
    memcpy(f1, f0, sizeof f1);
    f1[0] = 1.0 - strain;
    rc = tr_material_update(m, 1e-7, f0, f1, stress, state, ns, &info);
    if (rc < 0) {
        fprintf(stderr, "update: %s: %s\n", tr_status_str(rc), info.message);
        return 1;
    }
    printf("sigma11_pa = %.9e\n", stress[0]);
    printf("sigma22_pa = %.9e\n", stress[1]);
    printf("damage = %.9e\n", state[i_damage]);
    printf("temperature_k = %.9e\n", state[i_temperature]);
    printf("wave_speed_m_s = %.9e\n", info.wave_speed);

    /* nu0 = (3 K0 - 2 G0) / (2 (3 K0 + G0)), K0 = rho0 C0^2 (paper eq. 1). */
    {
        size_t i_rho = 0, i_c0 = 0, i_g = 0;
        double k0;
        tr_prop_index("density", &i_rho);
        tr_prop_index("bulk_sound_speed", &i_c0);
        tr_prop_index("shear_modulus", &i_g);
        k0 = props[i_rho] * props[i_c0] * props[i_c0];
        nu0 = (3 * k0 - 2 * props[i_g]) / (2 * (3 * k0 + props[i_g]));
    }
    printf("poisson_ratio = %.9e\n", nu0);

    /* Ramp axial compression with the sides free (F = diag(1 - e, 1 + nu0 e, 1 + nu0 e)) to ten
     * times the strain at 1e4 1/s, reporting the step-cut factor a host would retry with. */
    tr_material_state_init(m, state, ns);
    memcpy(f1, f0, sizeof f1);
    printf("%12s %14s %14s %12s %10s\n", "strain", "sigma11 [Pa]", "sigma22 [Pa]", "damage",
           "theta [K]");
    for (k = 1; k <= 100; k++) {
        double fa[9];
        double dt = 0.1 * strain / 1e4;
        memcpy(fa, f1, sizeof fa);
        f1[0] = 1.0 - 0.1 * strain * k;
        f1[4] = f1[8] = 1.0 + nu0 * 0.1 * strain * k;
        rc = tr_material_update(m, dt, fa, f1, stress, state, ns, &info);
        if (rc < 0) {
            fprintf(stderr, "step %d: %s: %s\n", k, tr_status_str(rc), info.message);
            break;
        }
        if (rc == TR_UNRELIABLE)
            fprintf(stderr, "step %d unreliable: a host would retry with dt * %g\n", k,
                    info.pnewdt);
        if (k % 10 == 0)
            printf("%12.5e %14.6e %14.6e %12.5e %10.4f\n", 0.1 * strain * k, stress[0],
                   stress[1], state[i_damage], state[i_temperature]);
    }
    free(state);
    tr_material_free(m);
    return 0;
}
