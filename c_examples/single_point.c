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
 * uniaxial strain (F = diag(1 - e, 1, 1)) and prints the result as `key = value` lines, then
 * ramps the same path to ten times the strain and prints stress, damage and temperature
 * (basalt grows no damage in uniaxial strain, MODEL_SPEC 23.3; try `pyrex 0.002`).
 */
#include "tonge_ramesh.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv) {
    const char *preset = argc > 1 ? argv[1] : "basalt";
    double strain = argc > 2 ? atof(argv[2]) : 1e-3;
    double props[64], f0[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, f1[9], stress[6];
    double *state;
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

    /* Ramp the same path to ten times the strain at 1e4 1/s, honouring the step-cut factor. */
    tr_material_state_init(m, state, ns);
    memcpy(f1, f0, sizeof f1);
    printf("%12s %14s %14s %12s %10s\n", "strain", "sigma11 [Pa]", "sigma22 [Pa]", "damage",
           "theta [K]");
    for (k = 1; k <= 100; k++) {
        double fa[9];
        double dt = 0.1 * strain / 1e4;
        memcpy(fa, f1, sizeof fa);
        f1[0] = 1.0 - 0.1 * strain * k;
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
