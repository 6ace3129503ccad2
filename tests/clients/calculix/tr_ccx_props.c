/*
 * tr_ccx_props.c: writes the CalculiX material cards of a Tonge-Ramesh material, through the
 * library's C ABI, for tests/clients/calculix.sh.
 *
 *   tr_ccx_props material NAME PRESET [prop=value ...]   *MATERIAL, *USER MATERIAL, *DEPVAR
 *                                                        (NSTATV = tr_umat_nstatv)
 *   tr_ccx_props elastic PRESET [prop=value ...]         "E, nu" of the undamaged material
 *   tr_ccx_props slot SLOT PRESET [prop=value ...]       1-based STATEV index of a state slot
 *
 * The properties are the preset's, with the overrides applied and validated by
 * tr_material_new (a bad override is an error naming the field and value).
 */
#include "tonge_ramesh.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_PROPS 256

/* The shortest %g text that reads back to exactly v (CalculiX reads fields of at most 20
 * characters). */
static const char *shortest(double v, char *buf, size_t len) {
    int p;
    for (p = 1; p <= 17; p++) {
        snprintf(buf, len, "%.*g", p, v);
        if (strtod(buf, NULL) == v) break;
    }
    return buf;
}

static int build(const char *preset, int argc, char **argv, double *props, TrMaterial **m) {
    char msg[256];
    size_t n = tr_props_len(), i;
    int k, rc;
    if (n > MAX_PROPS) return 1;
    rc = tr_props_preset(preset, props, n);
    if (rc != TR_OK) {
        fprintf(stderr, "tr_ccx_props: preset `%s`: %s\n", preset, tr_status_str(rc));
        return 1;
    }
    for (k = 0; k < argc; k++) {
        char *eq = strchr(argv[k], '=');
        if (!eq) {
            fprintf(stderr, "tr_ccx_props: `%s` is not prop=value\n", argv[k]);
            return 1;
        }
        *eq = '\0';
        rc = tr_prop_index(argv[k], &i);
        if (rc != TR_OK) {
            fprintf(stderr, "tr_ccx_props: unknown property `%s`\n", argv[k]);
            return 1;
        }
        props[i] = strtod(eq + 1, NULL);
    }
    rc = tr_material_new(props, n, m, msg, sizeof msg);
    if (rc != TR_OK) {
        fprintf(stderr, "tr_ccx_props: %s: %s\n", tr_status_str(rc), msg);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv) {
    double props[MAX_PROPS];
    TrMaterial *m = NULL;
    size_t n = tr_props_len(), i;
    if (argc >= 4 && strcmp(argv[1], "material") == 0) {
        if (build(argv[3], argc - 4, argv + 4, props, &m)) return 1;
        printf("*MATERIAL, NAME=%s\n*USER MATERIAL, CONSTANTS=%zu\n", argv[2], n);
        for (i = 0; i < n; i++) {
            char buf[32];
            printf("%s%s", shortest(props[i], buf, sizeof buf),
                   (i + 1) % 8 == 0 || i + 1 == n ? "\n" : ", ");
        }
        /* The library's state and the umat_status slot. */
        printf("*DEPVAR\n%zu\n", tr_umat_nstatv(m));
    } else if (argc >= 3 && strcmp(argv[1], "elastic") == 0) {
        double rho, c0, k, g;
        if (build(argv[2], argc - 3, argv + 3, props, &m)) return 1;
        tr_prop_index("density", &i);
        rho = props[i];
        tr_prop_index("bulk_sound_speed", &i);
        c0 = props[i];
        tr_prop_index("shear_modulus", &i);
        g = props[i];
        k = rho * c0 * c0;
        {
            char a[32], b[32];
            printf("%s, %s\n", shortest(9 * k * g / (3 * k + g), a, sizeof a),
                   shortest((3 * k - 2 * g) / (2 * (3 * k + g)), b, sizeof b));
        }
    } else if (argc >= 4 && strcmp(argv[1], "slot") == 0) {
        if (build(argv[3], argc - 4, argv + 4, props, &m)) return 1;
        if (tr_material_state_index(m, argv[2], &i) != TR_OK) {
            fprintf(stderr, "tr_ccx_props: no state slot `%s`\n", argv[2]);
            return 1;
        }
        printf("%zu\n", i + 1);
    } else {
        fprintf(stderr, "usage: tr_ccx_props material NAME PRESET [prop=value ...]\n"
                        "       tr_ccx_props elastic PRESET [prop=value ...]\n"
                        "       tr_ccx_props slot SLOT PRESET [prop=value ...]\n");
        return 2;
    }
    tr_material_free(m);
    return 0;
}
