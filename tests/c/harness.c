/*
 * C test harness of the tonge_ramesh C ABI: every function, every status code, a
 * uniaxial-stress driver, concurrent use of one material, and bad input of every kind with
 * the caller's stress and state unchanged afterwards. Built and run by tests/c_abi.rs;
 * prints "N passed, N failed" and exits non-zero when any check fails.
 *
 * The checks assert contracts (status codes, untouched buffers, agreement between entry
 * points) and physics derived from the properties (moduli, wave speeds, signs), never
 * numbers copied from the library's own output.
 */
/* fork, waitpid, dup2 and fileno for the abort_on_error check. */
#define _POSIX_C_SOURCE 200809L

#include "tonge_ramesh.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static int passed = 0;
static int failed = 0;

#define CHECK(cond, ...)                                                                   \
    do {                                                                                   \
        if (cond) {                                                                        \
            passed++;                                                                      \
        } else {                                                                           \
            failed++;                                                                      \
            printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);                         \
            printf(__VA_ARGS__);                                                           \
            printf("\n");                                                                  \
        }                                                                                  \
    } while (0)

#define NPROPS_MAX 64
#define NSTATE_MAX 512

static const double IDENT[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

static size_t prop(const char *name) {
    size_t i = (size_t)-1;
    int rc = tr_prop_index(name, &i);
    if (rc != TR_OK) {
        printf("FAIL: unknown property %s\n", name);
        failed++;
        exit(2);
    }
    return i;
}

static void preset(const char *name, double *props) {
    int rc = tr_props_preset(name, props, tr_props_len());
    if (rc != TR_OK) {
        printf("FAIL: preset %s: %s\n", name, tr_status_str(rc));
        exit(2);
    }
}

/* A material from a preset with one property changed (name NULL: none). */
static TrMaterial *make(const char *base, const char *name, double value) {
    double props[NPROPS_MAX];
    TrMaterial *m = NULL;
    char msg[256];
    int rc;
    preset(base, props);
    if (name) props[prop(name)] = value;
    rc = tr_material_new(props, tr_props_len(), &m, msg, sizeof msg);
    if (rc != TR_OK) {
        printf("FAIL: tr_material_new(%s, %s): %s\n", base, name ? name : "-", msg);
        exit(2);
    }
    return m;
}

static double basalt(const char *name) {
    double props[NPROPS_MAX];
    preset("basalt", props);
    return props[prop(name)];
}

static void diag(double *f, double a, double b, double c) {
    memcpy(f, IDENT, sizeof IDENT);
    f[0] = a;
    f[4] = b;
    f[8] = c;
}

static size_t slot(const TrMaterial *m, const char *name) {
    size_t i = (size_t)-1;
    if (tr_material_state_index(m, name, &i) != TR_OK) return (size_t)-1;
    return i;
}

/* ------------------------------------------------------------------------------------- */

static void test_library(void) {
    int codes[] = {TR_OK, TR_UNRELIABLE, TR_ERR_NULL_POINTER, TR_ERR_WRONG_SIZE,
                   TR_ERR_INVALID_PARAMETER, TR_ERR_NON_FINITE, TR_ERR_NON_PHYSICAL,
                   TR_ERR_INTEGRATION, TR_ERR_PANIC, TR_ERR_INVALID_ARGUMENT};
    size_t n = sizeof codes / sizeof codes[0], i, j;
    char msg[128];
    int rc;

    CHECK(tr_abi_version() == TR_ABI_VERSION, "abi %u vs header %u", tr_abi_version(),
          (unsigned)TR_ABI_VERSION);
    for (i = 0; i < n; i++) {
        const char *s = tr_status_str(codes[i]);
        CHECK(s != NULL && strlen(s) > 0, "status string of %d", codes[i]);
        for (j = 0; j < i; j++)
            CHECK(strcmp(s, tr_status_str(codes[j])) != 0, "codes %d and %d share a string",
                  codes[i], codes[j]);
    }
    CHECK(tr_status_str(12345) != NULL && strstr(tr_status_str(12345), "unknown") != NULL,
          "unknown code string");
    CHECK(tr_status_str(-12345) != NULL, "unknown negative code string");

    /* TR_ERR_PANIC: a panic inside the library comes back as a status, not an unwind. */
    rc = tr_debug_panic(msg, sizeof msg);
    CHECK(rc == TR_ERR_PANIC, "tr_debug_panic returned %d", rc);
    CHECK(strstr(msg, "panic") != NULL, "panic message: %s", msg);
    CHECK(tr_debug_panic(NULL, 0) == TR_ERR_PANIC, "panic without a buffer");
}

static void test_properties(void) {
    size_t n = tr_props_len(), i, j, k;
    double a[NPROPS_MAX], b[NPROPS_MAX];

    CHECK(n > 20 && n < NPROPS_MAX, "tr_props_len = %zu", n);
    for (i = 0; i < n; i++) {
        const char *name = tr_prop_name(i);
        CHECK(name != NULL && strlen(name) > 0, "name of property %zu", i);
        CHECK(tr_prop_unit(i) != NULL && strlen(tr_prop_unit(i)) > 0, "unit of %zu", i);
        CHECK(tr_prop_description(i) != NULL && strlen(tr_prop_description(i)) > 10,
              "description of %zu", i);
        if (name) {
            CHECK(tr_prop_index(name, &k) == TR_OK && k == i, "index of %s", name);
            for (j = 0; j < i; j++)
                CHECK(strcmp(name, tr_prop_name(j)) != 0, "duplicate name %s", name);
        }
    }
    CHECK(tr_prop_name(n) == NULL, "name past the end");
    CHECK(tr_prop_unit(n) == NULL, "unit past the end");
    CHECK(tr_prop_description(n) == NULL, "description past the end");
    CHECK(tr_prop_name((size_t)-1) == NULL, "name at SIZE_MAX");
    CHECK(strcmp(tr_prop_unit(prop("density")), "kg/m^3") == 0, "density unit %s",
          tr_prop_unit(prop("density")));
    CHECK(strcmp(tr_prop_unit(prop("shear_modulus")), "Pa") == 0, "shear_modulus unit");
    k = 77;
    CHECK(tr_prop_index("no_such_property", &k) == TR_ERR_INVALID_ARGUMENT && k == 77,
          "unknown property name");
    CHECK(tr_prop_index(NULL, &k) == TR_ERR_NULL_POINTER, "NULL name");
    CHECK(tr_prop_index("density", NULL) == TR_ERR_NULL_POINTER, "NULL index");

    /* Presets: the paper's Table 1 densities. */
    CHECK(tr_props_preset("basalt", a, n) == TR_OK, "basalt preset");
    CHECK(tr_props_preset("pyrex", b, n) == TR_OK, "pyrex preset");
    CHECK(a[prop("density")] == 2874.0 && b[prop("density")] == 2230.0,
          "densities %g %g", a[prop("density")], b[prop("density")]);
    CHECK(tr_props_preset("Basalt", b, n) == TR_OK && memcmp(a, b, n * sizeof a[0]) == 0,
          "preset names are case-insensitive");
    memcpy(b, a, sizeof a);
    CHECK(tr_props_preset("granite", b, n) == TR_ERR_INVALID_PARAMETER, "unknown preset");
    CHECK(tr_props_preset("", b, n) == TR_ERR_INVALID_PARAMETER, "empty preset name");
    CHECK(tr_props_preset(NULL, b, n) == TR_ERR_NULL_POINTER, "NULL preset name");
    CHECK(tr_props_preset("basalt", NULL, n) == TR_ERR_NULL_POINTER, "NULL props");
    CHECK(tr_props_preset("pyrex", b, n - 1) == TR_ERR_WRONG_SIZE, "short props");
    CHECK(tr_props_preset("pyrex", b, n + 1) == TR_ERR_WRONG_SIZE, "long props");
    CHECK(memcmp(a, b, n * sizeof a[0]) == 0, "props untouched by failed preset calls");
}

static int new_fails(double *props, size_t len, int want, const char *needle,
                     const char *what) {
    TrMaterial *sentinel = (TrMaterial *)(uintptr_t)0x1;
    TrMaterial *m = sentinel;
    char msg[256] = "x";
    int rc = tr_material_new(props, len, &m, msg, sizeof msg);
    int ok = rc == want && m == sentinel && (needle == NULL || strstr(msg, needle) != NULL);
    CHECK(ok, "%s: rc %d (want %d), msg `%s` (want `%s`)", what, rc, want, msg,
          needle ? needle : "");
    return ok;
}

static void test_material_new(void) {
    size_t n = tr_props_len(), i;
    double props[NPROPS_MAX], bad[NPROPS_MAX];
    TrMaterial *m = NULL;
    char msg[256] = "x", tiny[8];
    int rc;

    preset("basalt", props);
    rc = tr_material_new(props, n, &m, msg, sizeof msg);
    CHECK(rc == TR_OK && m != NULL && msg[0] == '\0', "basalt material: %d %s", rc, msg);
    tr_material_free(m);
    tr_material_free(NULL); /* a no-op: a crash here ends the harness, and the test with it */
    m = NULL;
    CHECK(tr_material_new(props, n, &m, NULL, 0) == TR_OK && m != NULL, "without a buffer");
    tr_material_free(m);

    new_fails(NULL, n, TR_ERR_NULL_POINTER, "props", "NULL props");
    CHECK(tr_material_new(props, n, NULL, msg, sizeof msg) == TR_ERR_NULL_POINTER &&
              strstr(msg, "out") != NULL,
          "NULL out: %s", msg);
    new_fails(props, n - 1, TR_ERR_WRONG_SIZE, "props", "short props");
    new_fails(props, n + 1, TR_ERR_WRONG_SIZE, "props", "long props");
    new_fails(props, 0, TR_ERR_WRONG_SIZE, "props", "empty props");

    /* NaN and infinity in every property, each named in the message. */
    for (i = 0; i < n; i++) {
        char what[96];
        memcpy(bad, props, sizeof props);
        bad[i] = NAN;
        snprintf(what, sizeof what, "NaN %s", tr_prop_name(i));
        new_fails(bad, n, TR_ERR_NON_FINITE, tr_prop_name(i), what);
        bad[i] = -INFINITY;
        snprintf(what, sizeof what, "-Inf %s", tr_prop_name(i));
        new_fails(bad, n, TR_ERR_NON_FINITE, tr_prop_name(i), what);
    }
    /* Out-of-range values, named with field and value. */
    {
        struct {
            const char *name;
            double value;
            const char *needle;
        } cases[] = {
            {"density", -1.0, "density"},
            {"density", 0.0, "density"},
            {"shear_modulus", -29e9, "shear_modulus"},
            {"flaw_angle", 2.0, "flaw_angle"},
            {"kappa1", 1.5, "kappa1"},
            {"kappa2", 0.6, "kappa2"},          /* cross-field: kappa2 < kappa1 */
            {"min_flaw_size", 2e-3, "min_flaw_size"}, /* cross-field: s_min < s_max */
            {"num_bins", 2.5, "num_bins"},
            {"num_bins", 0.0, "num_bins"},
            {"damage_model", 3.0, "damage_model"},
            {"heating", 0.5, "heating"},
            {"max_evaluations", 0.0, "max_evaluations"},
        };
        for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
            memcpy(bad, props, sizeof props);
            bad[prop(cases[i].name)] = cases[i].value;
            new_fails(bad, n, TR_ERR_INVALID_PARAMETER, cases[i].needle, cases[i].name);
        }
        memcpy(bad, props, sizeof props);
        bad[prop("density")] = -1.0;
        new_fails(bad, n, TR_ERR_INVALID_PARAMETER, "-1", "the value is in the message");
    }
    /* Message buffers: truncated, always NUL-terminated, never overrun. */
    memcpy(bad, props, sizeof props);
    bad[prop("density")] = -1.0;
    memset(tiny, 'z', sizeof tiny);
    rc = tr_material_new(bad, n, &m, tiny, 5);
    CHECK(rc == TR_ERR_INVALID_PARAMETER && strlen(tiny) == 4 && tiny[5] == 'z',
          "truncated message `%s`", tiny);
    memset(tiny, 'z', sizeof tiny);
    rc = tr_material_new(bad, n, &m, tiny, 1);
    CHECK(rc == TR_ERR_INVALID_PARAMETER && tiny[0] == '\0' && tiny[1] == 'z',
          "one-byte buffer");
    memset(tiny, 'z', sizeof tiny);
    rc = tr_material_new(bad, n, &m, tiny, 0);
    CHECK(rc == TR_ERR_INVALID_PARAMETER && tiny[0] == 'z', "zero-length buffer untouched");
    /* A misaligned props pointer is refused, not dereferenced. */
    {
        static double store[NPROPS_MAX + 1];
        const double *odd = (const double *)(const void *)((const char *)store + 1);
        new_fails((double *)(uintptr_t)odd, n, TR_ERR_INVALID_ARGUMENT, "aligned",
                  "misaligned props");
    }
}

static void test_state(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    TrMaterial *off = make("basalt", "damage_model", 0.0);
    size_t ns = tr_material_state_len(m), i, k;
    double state[NSTATE_MAX], copy[NSTATE_MAX];
    int has_temperature = 0, has_damage = 0;
    const char *u;

    CHECK(ns > 5 && ns < NSTATE_MAX, "state_len %zu", ns);
    for (i = 0; i < ns; i++) {
        const char *name = tr_material_state_name(m, i);
        CHECK(name != NULL && strlen(name) > 0, "state name %zu", i);
        CHECK(tr_material_state_unit(m, i) != NULL, "state unit %zu", i);
        CHECK(tr_material_state_description(m, i) != NULL &&
                  strlen(tr_material_state_description(m, i)) > 5,
              "state description %zu", i);
        if (name && strcmp(name, "temperature") == 0) has_temperature = 1;
        if (name && strcmp(name, "damage") == 0) has_damage = 1;
        if (name) CHECK(slot(m, name) == i, "state index of %s", name);
    }
    CHECK(has_temperature && has_damage, "state has temperature and damage");
    CHECK(tr_material_state_name(m, ns) == NULL, "state name past the end");
    CHECK(tr_material_state_unit(m, ns) == NULL, "state unit past the end");
    CHECK(tr_material_state_description(m, ns) == NULL, "state description past the end");
    u = tr_material_state_unit(m, slot(m, "temperature"));
    CHECK(u && strcmp(u, "K") == 0, "temperature unit %s", u ? u : "(null)");
    CHECK(tr_material_state_len(NULL) == 0, "state_len(NULL)");
    CHECK(tr_material_state_name(NULL, 0) == NULL, "state_name(NULL)");
    CHECK(tr_material_state_unit(NULL, 0) == NULL, "state_unit(NULL)");
    CHECK(tr_material_state_description(NULL, 0) == NULL, "state_description(NULL)");
    k = 5;
    CHECK(tr_material_state_index(m, "no_slot", &k) == TR_ERR_INVALID_ARGUMENT && k == 5,
          "unknown slot");
    CHECK(tr_material_state_index(NULL, "damage", &k) == TR_ERR_NULL_POINTER, "NULL handle");
    CHECK(tr_material_state_index(m, NULL, &k) == TR_ERR_NULL_POINTER, "NULL slot name");
    CHECK(tr_material_state_index(m, "damage", NULL) == TR_ERR_NULL_POINTER, "NULL index");

    /* Damage off: no damage slots, and the damage properties are reported unused. */
    CHECK(tr_material_state_len(off) < ns, "damage off shrinks the state");
    CHECK(slot(off, "damage") == (size_t)-1 && slot(off, "temperature") != (size_t)-1,
          "damage off: no damage slot, temperature kept");
    {
        int found = 0;
        for (i = 0; tr_material_unused_prop(off, i) != NULL; i++) {
            size_t j;
            CHECK(tr_prop_index(tr_material_unused_prop(off, i), &j) == TR_OK,
                  "unused names are property names");
            if (strcmp(tr_material_unused_prop(off, i), "fracture_toughness") == 0) found = 1;
        }
        CHECK(found, "fracture_toughness unused with damage off");
        for (i = 0; tr_material_unused_prop(m, i) != NULL; i++)
            CHECK(strcmp(tr_material_unused_prop(m, i), "fracture_toughness") != 0,
                  "fracture_toughness used with damage on");
        CHECK(tr_material_unused_prop(NULL, 0) == NULL, "unused_prop(NULL)");
    }

    /* Initial state: temperature = initial_temperature, damage 0. */
    for (i = 0; i < ns; i++) state[i] = -7.0;
    CHECK(tr_material_state_init(m, state, ns) == TR_OK, "state_init");
    CHECK(state[slot(m, "temperature")] == basalt("initial_temperature"), "initial theta");
    CHECK(state[slot(m, "damage")] == 0.0, "initial damage");
    memcpy(copy, state, sizeof state);
    CHECK(tr_material_state_init(m, state, ns - 1) == TR_ERR_WRONG_SIZE, "short state");
    CHECK(tr_material_state_init(m, state, ns + 1) == TR_ERR_WRONG_SIZE, "long state");
    CHECK(tr_material_state_init(m, NULL, ns) == TR_ERR_NULL_POINTER, "NULL state");
    CHECK(tr_material_state_init(NULL, state, ns) == TR_ERR_NULL_POINTER, "NULL handle");
    CHECK(memcmp(copy, state, ns * sizeof state[0]) == 0, "state untouched by errors");

    /* No heating and no damage: an empty state, NULL allowed. */
    {
        double props[NPROPS_MAX];
        TrMaterial *e = NULL;
        double s[6];
        preset("basalt", props);
        props[prop("damage_model")] = 0;
        props[prop("heating")] = 0;
        CHECK(tr_material_new(props, tr_props_len(), &e, NULL, 0) == TR_OK, "empty-state material");
        CHECK(tr_material_state_len(e) == 0, "empty state");
        CHECK(tr_material_state_init(e, NULL, 0) == TR_OK, "init of an empty state");
        {
            double f1[9];
            diag(f1, 0.999, 1, 1);
            CHECK(tr_material_update(e, 1e-6, IDENT, f1, s, NULL, 0, NULL) == TR_OK &&
                      s[0] < 0,
                  "update with an empty state");
        }
        tr_material_free(e);
    }
    tr_material_free(off);
    tr_material_free(m);
}

/* The undamaged response of basalt at a row-major F reached from (F = I, theta = theta_init =
 * theta0) along the isentrope, from the properties alone (MODEL_SPEC 22.3 a, c, g, 23.1,
 * 23.7): the pressure P0 = pH (1 - G0 eta / 2) + G0 rho0 E with E(eta) integrated here from
 * dE/deta = P0 / rho0 (RK4, 4000 steps), independently of the library's EOS table. */
typedef struct {
    double stress[6];       /* Cauchy, 11 22 33 12 13 23 [Pa] */
    double temperature;     /* theta_init exp(Gamma0 eta) [K] */
    double stored_energy;   /* W / rho0 = E + G0 (tr bbar - 3) / (2 rho0) [J/kg] */
    double wave_speed;      /* c_L of 23.7 [m/s] */
    double bulk, shear;     /* frozen-state tangent moduli: J K_t and G0 (tr bbar / 3) / J */
} Undamaged;

static double mie_gruneisen(double eta, double e, double *ph, double *dph) {
    double rho = basalt("density"), c0 = basalt("bulk_sound_speed"), k0 = rho * c0 * c0;
    double s = basalt("hugoniot_slope"), g = basalt("gruneisen_gamma");
    if (eta > 0) {
        double den = 1 - s * eta;
        *ph = k0 * eta / (den * den);
        *dph = k0 * (1 + s * eta) / (den * den * den);
    } else {
        *ph = k0 * eta;
        *dph = k0;
    }
    return *ph * (1 - 0.5 * g * eta) + g * rho * e;
}

static Undamaged undamaged(const double *f) {
    Undamaged u;
    double rho = basalt("density"), g0 = basalt("shear_modulus"), gam = basalt("gruneisen_gamma");
    double j = f[0] * (f[4] * f[8] - f[5] * f[7]) - f[1] * (f[3] * f[8] - f[5] * f[6]) +
               f[2] * (f[3] * f[7] - f[4] * f[6]);
    double eta = 1 - j, e = 0, h = eta / 4000, ph, dph, p0, kt, b[9], scale, tr;
    const int pairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    int k, a, c;
    for (k = 0; k < 4000; k++) {
        double x = k * h, k1, k2, k3, k4;
        k1 = mie_gruneisen(x, e, &ph, &dph) / rho;
        k2 = mie_gruneisen(x + 0.5 * h, e + 0.5 * h * k1, &ph, &dph) / rho;
        k3 = mie_gruneisen(x + 0.5 * h, e + 0.5 * h * k2, &ph, &dph) / rho;
        k4 = mie_gruneisen(x + h, e + h * k3, &ph, &dph) / rho;
        e += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    p0 = mie_gruneisen(eta, e, &ph, &dph);
    /* K_t = dP0/deta along the isentrope (3.4), dE/deta = P0 / rho0 */
    kt = eta > 0 ? dph * (1 - 0.5 * gam * eta) - 0.5 * gam * ph + gam * p0 : dph;
    for (a = 0; a < 3; a++)
        for (c = 0; c < 3; c++)
            b[3 * a + c] = f[3 * a] * f[3 * c] + f[3 * a + 1] * f[3 * c + 1] +
                           f[3 * a + 2] * f[3 * c + 2];
    scale = pow(j, -2.0 / 3.0);
    tr = scale * (b[0] + b[4] + b[8]);
    for (k = 0; k < 6; k++) {
        int p = pairs[k][0], q = pairs[k][1];
        double dev = scale * b[3 * p + q] - (p == q ? tr / 3 : 0);
        u.stress[k] = (p == q ? -p0 : 0) + g0 * dev / j;
    }
    u.temperature = basalt("initial_temperature") * exp(gam * eta);
    u.stored_energy = e + 0.5 * g0 * (tr - 3) / rho;
    u.wave_speed = sqrt((j * kt + 4.0 / 3.0 * g0 * (tr / 3) / j) / (rho / j));
    u.bulk = j * kt;
    u.shear = g0 * (tr / 3) / j;
    return u;
}

static int rel_close(double got, double want, double tol) {
    return fabs(got - want) <= tol * fabs(want);
}

/* One update on a copy of an initial state; returns the status. */
static int step(const TrMaterial *m, double dt, const double *f0, const double *f1,
                double *stress, double *state, TrStepInfo *info) {
    return tr_material_update(m, dt, f0, f1, stress, state, tr_material_state_len(m), info);
}

static void test_update(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    size_t ns = tr_material_state_len(m);
    double state[NSTATE_MAX], f1[9], s[6];
    double rho = basalt("density"), c0 = basalt("bulk_sound_speed"), g0 = basalt("shear_modulus");
    double k0 = rho * c0 * c0, mod = k0 + 4.0 / 3.0 * g0;
    TrStepInfo info;
    int rc;

    tr_material_state_init(m, state, ns);
    diag(f1, 0.999, 1, 1);
    memset(&info, 0x55, sizeof info);
    rc = step(m, 1e-7, IDENT, f1, s, state, &info);
    CHECK(rc == TR_OK && info.status == TR_OK, "uniaxial strain: %d %s", rc, info.message);
    /* Small uniaxial strain F = diag(0.999, 1, 1): MODEL_SPEC 23.3 prints sigma11 =
       -8.9481254e7 Pa and sigma22 = -3.1413506e7 Pa (at theta0 = theta_init = 298 K; with
       theta_init = theta0 the pressure depends on eta alone, 23.1, so also at the preset's
       295 K): 1e-7, the 8 printed digits. Against the closed form of undamaged(): stress
       1e-10 (the library's EOS table is better than 1e-8 in E, which enters sigma at 1e-10
       here), temperature 1e-13 (an exact exponential: round-off), stored energy and wave
       speed 1e-8 (the table's accuracy in E). */
    {
        Undamaged u = undamaged(f1);
        CHECK(rel_close(s[0], -8.9481254e7, 1e-7), "sigma11 %.10e vs MODEL_SPEC 23.3", s[0]);
        CHECK(rel_close(s[1], -3.1413506e7, 1e-7), "sigma22 %.10e vs MODEL_SPEC 23.3", s[1]);
        CHECK(rel_close(s[0], u.stress[0], 1e-10) && rel_close(s[1], u.stress[1], 1e-10),
              "sigma11 %.12e vs %.12e, sigma22 %.12e vs %.12e", s[0], u.stress[0], s[1],
              u.stress[1]);
        CHECK(rel_close(state[slot(m, "temperature")], u.temperature, 1e-13),
              "isentropic temperature %.15g vs %.15g", state[slot(m, "temperature")],
              u.temperature);
        CHECK(rel_close(info.wave_speed, u.wave_speed, 1e-8), "wave speed %.12e vs %.12e",
              info.wave_speed, u.wave_speed);
        CHECK(rel_close(info.stored_energy, u.stored_energy, 1e-8) &&
                  info.dissipated_energy == 0,
              "energies %.12e (expected %.12e) %g", info.stored_energy, u.stored_energy,
              info.dissipated_energy);
        /* the limit moduli of 17.9 from Table 1, to their 5 printed digits (half a unit: 5e5 Pa) */
        CHECK(fabs(mod - 8.9364e10) <= 0.5e6 && fabs(k0 - 2.0 / 3.0 * g0 - 3.1364e10) <= 0.5e6,
              "K0 + 4/3 G0 = %g, K0 - 2/3 G0 = %g", mod, k0 - 2.0 / 3.0 * g0);
    }
    CHECK(s[1] == s[2] && s[3] == 0 && s[4] == 0 && s[5] == 0, "symmetry of the response");
    CHECK(info.pnewdt == 1.0 && info.message[0] == '\0' && info.failed_now == 0,
          "reliable report");
    /* Pure rotation: no stress. */
    {
        double r[9] = {0.6, -0.8, 0, 0.8, 0.6, 0, 0, 0, 1};
        tr_material_state_init(m, state, ns);
        rc = step(m, 1e-7, IDENT, r, s, state, NULL);
        CHECK(rc == TR_OK && fabs(s[0]) < 1e-3 && fabs(s[3]) < 1e-3 && fabs(s[1]) < 1e-3,
              "rotation is stress-free: %g %g %g", s[0], s[1], s[3]);
    }
    /* Simple shear: sigma12 = G0 * gamma to first order. */
    {
        double f[9];
        memcpy(f, IDENT, sizeof f);
        f[1] = 1e-4;
        tr_material_state_init(m, state, ns);
        rc = step(m, 1e-7, IDENT, f, s, state, NULL);
        /* J = 1 and dev(bbar)_12 = b_12 = 1e-4 exactly: sigma12 = G0 1e-4 to round-off. */
        CHECK(rc == TR_OK && rel_close(s[3], g0 * 1e-4, 1e-12), "shear %.15g vs %.15g", s[3],
              g0 * 1e-4);
    }
    /* info may be NULL. */
    tr_material_state_init(m, state, ns);
    CHECK(step(m, 1e-7, IDENT, f1, s, state, NULL) == TR_OK, "NULL info");

    /* TR_UNRELIABLE: a cap of one evaluation with a step that grows damage. */
    {
        TrMaterial *capped = make("basalt", "max_evaluations", 1.0);
        double f[9];
        diag(f, 0.99, 1.0025, 1.0025);
        tr_material_state_init(capped, state, ns);
        rc = step(capped, 1e-6, IDENT, f, s, state, &info);
        CHECK(rc == TR_UNRELIABLE && info.status == TR_UNRELIABLE, "unreliable: %d", rc);
        CHECK(info.pnewdt < 1.0 && info.pnewdt > 0.0, "pnewdt %g", info.pnewdt);
        CHECK(state[slot(capped, "damage")] > 0, "damage grew");
        tr_material_free(capped);
    }
    tr_material_free(m);
}

/* Calls update with bad input; checks the code, the report, and untouched buffers. */
static void expect_failure(const TrMaterial *m, double dt, const double *f0, const double *f1,
                           double *state, size_t len, int want, const char *needle,
                           const char *what) {
    double s[6] = {1, 2, 3, 4, 5, 6}, s_copy[6];
    double copy[NSTATE_MAX];
    TrStepInfo info;
    int rc;
    size_t n = state && len < NSTATE_MAX ? len : 0;
    memcpy(s_copy, s, sizeof s);
    if (n) memcpy(copy, state, n * sizeof(double));
    memset(&info, 0, sizeof info);
    rc = tr_material_update(m, dt, f0, f1, s, state, len, &info);
    CHECK(rc == want && info.status == want, "%s: rc %d info %d (want %d) `%s`", what, rc,
          info.status, want, info.message);
    CHECK(memcmp(s, s_copy, sizeof s) == 0, "%s: stress untouched", what);
    CHECK(n == 0 || memcmp(copy, state, n * sizeof(double)) == 0, "%s: state untouched", what);
    CHECK(needle == NULL || strstr(info.message, needle) != NULL, "%s: message `%s` lacks `%s`",
          what, info.message, needle ? needle : "");
    CHECK(info.pnewdt > 0 && info.pnewdt <= 1, "%s: pnewdt %g", what, info.pnewdt);
}

static void test_bad_updates(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    size_t ns = tr_material_state_len(m), i;
    double state[NSTATE_MAX], f0[9], f1[9];
    double bad_values[] = {NAN, INFINITY, -INFINITY};
    char what[96];

    tr_material_state_init(m, state, ns);
    diag(f1, 0.999, 1, 1);
    memcpy(f0, IDENT, sizeof f0);

    expect_failure(NULL, 1e-6, f0, f1, state, ns, TR_ERR_NULL_POINTER, "material", "NULL m");
    expect_failure(m, 1e-6, NULL, f1, state, ns, TR_ERR_NULL_POINTER, "f0", "NULL f0");
    expect_failure(m, 1e-6, f0, NULL, state, ns, TR_ERR_NULL_POINTER, "f1", "NULL f1");
    expect_failure(m, 1e-6, f0, f1, NULL, ns, TR_ERR_NULL_POINTER, "state", "NULL state");
    {
        double st[NSTATE_MAX];
        memcpy(st, state, sizeof st);
        CHECK(tr_material_update(m, 1e-6, f0, f1, NULL, st, ns, NULL) == TR_ERR_NULL_POINTER &&
                  memcmp(st, state, ns * sizeof st[0]) == 0,
              "NULL stress");
    }
    expect_failure(m, 1e-6, f0, f1, state, ns - 1, TR_ERR_WRONG_SIZE, "state", "short state");
    expect_failure(m, 1e-6, f0, f1, state, ns + 1, TR_ERR_WRONG_SIZE, "state", "long state");
    expect_failure(m, 1e-6, f0, f1, state, 0, TR_ERR_WRONG_SIZE, "state", "empty state");
    expect_failure(m, NAN, f0, f1, state, ns, TR_ERR_NON_FINITE, "dt", "NaN dt");
    expect_failure(m, INFINITY, f0, f1, state, ns, TR_ERR_NON_FINITE, "dt", "Inf dt");
    expect_failure(m, -1e-6, f0, f1, state, ns, TR_ERR_INVALID_ARGUMENT, "dt", "negative dt");
    for (i = 0; i < 9; i++) {
        size_t v;
        for (v = 0; v < 3; v++) {
            double g[9];
            memcpy(g, f0, sizeof g);
            g[i] = bad_values[v];
            snprintf(what, sizeof what, "f0[%zu] = %g", i, bad_values[v]);
            expect_failure(m, 1e-6, g, f1, state, ns, TR_ERR_NON_FINITE, "F0", what);
            memcpy(g, f1, sizeof g);
            g[i] = bad_values[v];
            snprintf(what, sizeof what, "f1[%zu] = %g", i, bad_values[v]);
            expect_failure(m, 1e-6, f0, g, state, ns, TR_ERR_NON_FINITE, "F1", what);
        }
    }
    for (i = 0; i < ns; i++) {
        double st[NSTATE_MAX];
        memcpy(st, state, sizeof st);
        st[i] = NAN;
        snprintf(what, sizeof what, "NaN in state slot %s", tr_material_state_name(m, i));
        expect_failure(m, 1e-6, f0, f1, st, ns, TR_ERR_NON_FINITE,
                       tr_material_state_name(m, i), what);
        st[i] = INFINITY;
        expect_failure(m, 1e-6, f0, f1, st, ns, TR_ERR_NON_FINITE, "finite", "Inf in state");
    }
    {
        double g[9];
        diag(g, -1, 1, 1);
        expect_failure(m, 1e-6, f0, g, state, ns, TR_ERR_NON_PHYSICAL, "det F", "det F1 < 0");
        expect_failure(m, 1e-6, g, f1, state, ns, TR_ERR_NON_PHYSICAL, "det F", "det F0 < 0");
        diag(g, 0, 1, 1);
        expect_failure(m, 1e-6, f0, g, state, ns, TR_ERR_NON_PHYSICAL, "det F", "det F1 = 0");
        diag(g, 0.05, 1, 1);
        expect_failure(m, 1e-6, f0, g, state, ns, TR_ERR_NON_PHYSICAL, "eta_cap",
                       "compression beyond the EOS cap");
    }
    {
        double st[NSTATE_MAX];
        memcpy(st, state, sizeof st);
        st[slot(m, "temperature")] = -1.0;
        expect_failure(m, 1e-6, f0, f1, st, ns, TR_ERR_NON_PHYSICAL, "temperature",
                       "negative temperature");
        memcpy(st, state, sizeof st);
        st[slot(m, "wing_length_0")] = -1e-6;
        expect_failure(m, 1e-6, f0, f1, st, ns, TR_ERR_NON_PHYSICAL, "wing_length_0",
                       "negative wing length");
    }
    /* Overlapping stress and state, and a misaligned array. */
    {
        double buf[NSTATE_MAX + 6];
        TrStepInfo info;
        tr_material_state_init(m, buf, ns);
        memcpy(buf + ns, buf, 6 * sizeof(double));
        CHECK(tr_material_update(m, 1e-6, f0, f1, buf + 2, buf, ns, &info) ==
                  TR_ERR_INVALID_ARGUMENT && strstr(info.message, "overlap") != NULL,
              "overlap: %s", info.message);
        CHECK(tr_material_update(m, 1e-6, (const double *)(const void *)((const char *)f0 + 1),
                                 f1, buf + ns, buf, ns, &info) == TR_ERR_INVALID_ARGUMENT,
              "misaligned f0: %s", info.message);
    }
    tr_material_free(m);
}

/* ------------------------------------------------------------------------------------- */

#define NB 5

static void test_batch(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    size_t ns = tr_material_state_len(m), p, c;
    double f0[NB * 9], f1[NB * 9], stress[NB * 6], state[NB * NSTATE_MAX];
    double ref_s[NB][6], ref_x[NB][NSTATE_MAX];
    double cm_f1[9 * NB], cm_stress[6 * NB], cm_state[NSTATE_MAX * NB];
    TrStepInfo infos[NB], ref_i[NB];
    TrBatchReport rep;
    char msg[256];
    int rc;
    double dt = 1e-6;

    /* Five points, from rest to compressions of increasing size (the last ones damage). */
    for (p = 0; p < NB; p++) {
        memcpy(f0 + 9 * p, IDENT, sizeof IDENT);
        diag(f1 + 9 * p, 1.0 - 0.002 * (double)(p + 1), 1.0 + 0.0005 * (double)(p + 1),
             1.0 + 0.0005 * (double)(p + 1));
        tr_material_state_init(m, ref_x[p], ns);
        rc = tr_material_update(m, dt, f0 + 9 * p, f1 + 9 * p, ref_s[p], ref_x[p], ns,
                                &ref_i[p]);
        CHECK(rc >= 0, "reference point %zu: %s", p, ref_i[p].message);
    }

    /* Point-major (MGIS-like). */
    {
        TrStrided a = {f0, NB * 9, 9, 1}, b = {f1, NB * 9, 9, 1};
        TrStridedMut s = {stress, NB * 6, 6, 1}, x = {state, NB * ns, ns, 1};
        for (p = 0; p < NB; p++) tr_material_state_init(m, state + p * ns, ns);
        rc = tr_material_update_batch(m, dt, NB, a, b, s, x, infos, &rep, msg, sizeof msg);
        CHECK(rc == TR_OK && rep.status == TR_OK && rep.updated == NB && rep.failed == 0 &&
                  rep.first_failed == SIZE_MAX && msg[0] == '\0',
              "point-major batch: %d %s", rc, msg);
        for (p = 0; p < NB; p++) {
            CHECK(memcmp(stress + 6 * p, ref_s[p], sizeof ref_s[p]) == 0,
                  "batch stress %zu equals single update", p);
            CHECK(memcmp(state + ns * p, ref_x[p], ns * sizeof(double)) == 0,
                  "batch state %zu equals single update", p);
            CHECK(infos[p].status == ref_i[p].status && infos[p].pnewdt == ref_i[p].pnewdt &&
                      infos[p].dissipated_energy == ref_i[p].dissipated_energy,
                  "batch info %zu", p);
        }
        CHECK(rep.max_wave_speed >= infos[0].wave_speed && rep.min_pnewdt == 1.0,
              "report wave speed and pnewdt");
        /* NULL infos and report. */
        for (p = 0; p < NB; p++) tr_material_state_init(m, state + p * ns, ns);
        rc = tr_material_update_batch(m, dt, NB, a, b, s, x, NULL, NULL, NULL, 0);
        CHECK(rc == TR_OK && memcmp(state + ns * (NB - 1), ref_x[NB - 1], ns * sizeof(double)) == 0,
              "batch without infos or report");
    }

    /* Component-major (VUMAT-like): component c of point p at c * NB + p. */
    {
        TrStrided b = {cm_f1, 9 * NB, 1, NB}, a = {IDENT, 9, 0, 1};
        TrStridedMut s = {cm_stress, 6 * NB, 1, NB}, x = {cm_state, ns * NB, 1, NB};
        double init[NSTATE_MAX];
        tr_material_state_init(m, init, ns);
        for (p = 0; p < NB; p++) {
            for (c = 0; c < 9; c++) cm_f1[c * NB + p] = f1[9 * p + c];
            for (c = 0; c < ns; c++) cm_state[c * NB + p] = init[c];
        }
        /* f0 with point stride 0: every point starts from the same F. */
        rc = tr_material_update_batch(m, dt, NB, a, b, s, x, NULL, &rep, msg, sizeof msg);
        CHECK(rc == TR_OK && rep.updated == NB, "component-major batch: %d %s", rc, msg);
        for (p = 0; p < NB; p++) {
            int same = 1;
            for (c = 0; c < 6; c++) same &= cm_stress[c * NB + p] == ref_s[p][c];
            for (c = 0; c < ns; c++) same &= cm_state[c * NB + p] == ref_x[p][c];
            CHECK(same, "component-major point %zu equals single update", p);
        }
    }

    /* Bad points in the middle: the others are updated, the bad ones untouched. */
    {
        TrStrided a = {f0, NB * 9, 9, 1}, b = {f1, NB * 9, 9, 1};
        TrStridedMut s = {stress, NB * 6, 6, 1}, x = {state, NB * ns, ns, 1};
        double keep_s[NB * 6], keep_x[NB * NSTATE_MAX];
        double g[NB * 9];
        memcpy(g, f1, sizeof g);
        g[9 * 1 + 4] = NAN;   /* point 1: NaN in F1 */
        g[9 * 3 + 0] = -1.0;  /* point 3: det F1 < 0 */
        b.data = g;
        for (p = 0; p < NB; p++) tr_material_state_init(m, state + p * ns, ns);
        for (p = 0; p < NB * 6; p++) stress[p] = 42.0;
        memcpy(keep_s, stress, sizeof keep_s);
        memcpy(keep_x, state, NB * ns * sizeof(double));
        rc = tr_material_update_batch(m, dt, NB, a, b, s, x, infos, &rep, msg, sizeof msg);
        CHECK(rc == TR_ERR_NON_FINITE && rep.status == rc, "first failure's code: %d", rc);
        CHECK(rep.first_failed == 1 && rep.failed == 2 && rep.updated == 3,
              "counts: first %zu failed %zu updated %zu", rep.first_failed, rep.failed,
              rep.updated);
        CHECK(rep.min_pnewdt == 0.5, "min pnewdt %g", rep.min_pnewdt);
        CHECK(strstr(msg, "F1[4]") != NULL, "first message `%s`", msg);
        CHECK(infos[1].status == TR_ERR_NON_FINITE && infos[3].status == TR_ERR_NON_PHYSICAL,
              "per-point codes %d %d", infos[1].status, infos[3].status);
        CHECK(strstr(infos[3].message, "det F") != NULL, "per-point message `%s`",
              infos[3].message);
        for (p = 0; p < NB; p++) {
            int bad = p == 1 || p == 3;
            const double *want_s = bad ? keep_s + 6 * p : ref_s[p];
            const double *want_x = bad ? keep_x + ns * p : ref_x[p];
            CHECK(memcmp(stress + 6 * p, want_s, 6 * sizeof(double)) == 0, "stress of point %zu",
                  p);
            CHECK(memcmp(state + ns * p, want_x, ns * sizeof(double)) == 0, "state of point %zu",
                  p);
        }
    }

    /* Argument errors: nothing is touched. */
    {
        TrStrided a = {f0, NB * 9, 9, 1}, b = {f1, NB * 9, 9, 1};
        TrStridedMut s = {stress, NB * 6, 6, 1}, x = {state, NB * ns, ns, 1};
        double keep_s[NB * 6], keep_x[NB * NSTATE_MAX];
        struct {
            int which;
            size_t len;
            int want;
            const char *needle;
        } cases[] = {
            {0, NB * 9 - 1, TR_ERR_WRONG_SIZE, "f0"},
            {1, 9, TR_ERR_WRONG_SIZE, "f1"},
            {2, NB * 6 - 1, TR_ERR_WRONG_SIZE, "stress"},
            {3, NB * ns - 1, TR_ERR_WRONG_SIZE, "state"},
        };
        size_t k;
        memcpy(keep_s, stress, sizeof keep_s);
        memcpy(keep_x, state, NB * ns * sizeof(double));
        for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
            TrStrided aa = a, bb = b;
            TrStridedMut ss = s, xx = x;
            if (cases[k].which == 0) aa.len = cases[k].len;
            if (cases[k].which == 1) bb.len = cases[k].len;
            if (cases[k].which == 2) ss.len = cases[k].len;
            if (cases[k].which == 3) xx.len = cases[k].len;
            rc = tr_material_update_batch(m, dt, NB, aa, bb, ss, xx, infos, &rep, msg, sizeof msg);
            CHECK(rc == cases[k].want && rep.status == rc && rep.updated == 0 &&
                      strstr(msg, cases[k].needle) != NULL,
                  "batch size error %zu: %d `%s`", k, rc, msg);
        }
        {
            TrStridedMut xx = x;
            xx.point_stride = ns + 1; /* a stride that runs past the end */
            rc = tr_material_update_batch(m, dt, NB, a, b, s, xx, NULL, &rep, msg, sizeof msg);
            CHECK(rc == TR_ERR_WRONG_SIZE, "stride past the end: %d %s", rc, msg);
        }
        {
            TrStrided aa = a;
            aa.data = NULL;
            rc = tr_material_update_batch(m, dt, NB, aa, b, s, x, NULL, &rep, msg, sizeof msg);
            CHECK(rc == TR_ERR_NULL_POINTER && strstr(msg, "f0") != NULL, "NULL f0 data");
            rc = tr_material_update_batch(NULL, dt, NB, a, b, s, x, NULL, &rep, msg, sizeof msg);
            CHECK(rc == TR_ERR_NULL_POINTER, "NULL material");
        }
        {
            TrStridedMut ss = s;
            ss.point_stride = 3; /* points would share stress components */
            rc = tr_material_update_batch(m, dt, NB, a, b, ss, x, NULL, &rep, msg, sizeof msg);
            CHECK(rc == TR_ERR_INVALID_ARGUMENT && strstr(msg, "share memory") != NULL,
                  "aliasing stress strides: %s", msg);
        }
        {
            TrStridedMut ss = {state + 1, 6 * NB, 6, 1};
            rc = tr_material_update_batch(m, dt, NB, a, b, ss, x, NULL, &rep, msg, sizeof msg);
            CHECK(rc == TR_ERR_INVALID_ARGUMENT && strstr(msg, "overlap") != NULL,
                  "stress overlapping state: %s", msg);
        }
        rc = tr_material_update_batch(m, dt, NB, a, b, s, x, (TrStepInfo *)(void *)state, &rep,
                                      msg, sizeof msg);
        CHECK(rc == TR_ERR_INVALID_ARGUMENT && strstr(msg, "infos overlaps state") != NULL,
              "infos overlapping state: %s", msg);
        rc = tr_material_update_batch(m, NAN, NB, a, b, s, x, NULL, &rep, msg, sizeof msg);
        CHECK(rc == TR_ERR_NON_FINITE && strstr(msg, "dt") != NULL, "NaN dt: %s", msg);
        rc = tr_material_update_batch(m, -1.0, NB, a, b, s, x, infos, &rep, msg, sizeof msg);
        CHECK(rc == TR_ERR_INVALID_ARGUMENT && rep.failed == NB && rep.updated == 0 &&
                  infos[0].status == TR_ERR_INVALID_ARGUMENT,
              "negative dt fails every point: %d %s", rc, msg);
        CHECK(memcmp(stress, keep_s, sizeof keep_s) == 0 &&
                  memcmp(state, keep_x, NB * ns * sizeof(double)) == 0,
              "argument errors touch nothing");
        /* n = 0: nothing to do, every pointer may be NULL. */
        {
            TrStrided z = {NULL, 0, 0, 0};
            TrStridedMut zm = {NULL, 0, 0, 0};
            rc = tr_material_update_batch(m, dt, 0, z, z, zm, zm, NULL, &rep, NULL, 0);
            CHECK(rc == TR_OK && rep.updated == 0 && rep.first_failed == SIZE_MAX, "empty batch");
        }
    }
    tr_material_free(m);
}

/* More points than one internal chunk, failures beyond it. */
static void test_large_batch(void) {
    enum { N = 77 };
    TrMaterial *m = make("pyrex", NULL, 0);
    size_t ns = tr_material_state_len(m), p;
    static double f1[N * 9], stress[N * 6], state[N * NSTATE_MAX];
    static TrStepInfo infos[N];
    TrBatchReport rep;
    TrStrided a = {IDENT, 9, 0, 1}, b = {f1, N * 9, 9, 1};
    TrStridedMut s = {stress, N * 6, 6, 1}, x;
    int rc;
    for (p = 0; p < N; p++) {
        diag(f1 + 9 * p, 1.0 - 1e-4 * (double)p, 1, 1);
        tr_material_state_init(m, state + ns * p, ns);
    }
    f1[9 * 40 + 8] = 0.0;       /* det = 0 */
    f1[9 * 70 + 2] = INFINITY;  /* non-finite */
    x.data = state;
    x.len = N * ns;
    x.point_stride = ns;
    x.component_stride = 1;
    rc = tr_material_update_batch(m, 1e-6, N, a, b, s, x, infos, &rep, NULL, 0);
    CHECK(rc == TR_ERR_NON_PHYSICAL && rep.first_failed == 40 && rep.failed == 2 &&
              rep.updated == N - 2,
          "large batch: rc %d first %zu failed %zu", rc, rep.first_failed, rep.failed);
    CHECK(infos[40].status == TR_ERR_NON_PHYSICAL && infos[70].status == TR_ERR_NON_FINITE &&
              infos[76].status == TR_OK && infos[0].status == TR_OK,
          "large batch per-point codes");
    /* Stress grows with compression, monotonically, across chunk boundaries. */
    for (p = 1; p < 40; p++)
        CHECK(stress[6 * p] < stress[6 * (p - 1)], "monotone stress at %zu", p);
    tr_material_free(m);
}

/* ------------------------------------------------------------------------------------- */
/* Abaqus entry points called from C, as a host would. */

static void test_umat(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    double props[NPROPS_MAX];
    int nprops = (int)tr_props_len(), ns = (int)tr_material_state_len(m);
    int ndi = 3, nshr = 3, ntens = 6, nstatv = (int)tr_umat_nstatv(m), noel = 1, npt = 1;
    double stress[6] = {0}, statev[NSTATE_MAX], ddsdde[36], f0[9], f1[9], f1_row[9];
    double dtime = 1e-6, pnewdt = 1e30, sse = 0, spd = 0, temp = 0;
    double ref_s[6], ref_x[NSTATE_MAX];
    int i, j;

    preset("basalt", props);
    memset(statev, 0, sizeof statev); /* Abaqus starts STATEV at zero */
    memcpy(f0, IDENT, sizeof f0);
    /* F1 with shear, column-major for Fortran: a(i,j) at i + 3j. */
    diag(f1_row, 0.999, 1.0002, 1.0001);
    f1_row[1] = 2e-4;
    f1_row[5] = -1e-4;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) f1[i + 3 * j] = f1_row[3 * i + j];

    umat_(stress, statev, ddsdde, &sse, &spd, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL,
          &dtime, &temp, NULL, NULL, NULL, NULL, &ndi, &nshr, &ntens, &nstatv, props, &nprops,
          NULL, NULL, &pnewdt, NULL, f0, f1, &noel, &npt, NULL, NULL, NULL, NULL, 0);

    tr_material_state_init(m, ref_x, (size_t)ns);
    CHECK(tr_material_update(m, dtime, IDENT, f1_row, ref_s, ref_x, (size_t)ns, NULL) == TR_OK,
          "reference update");
    CHECK(memcmp(stress, ref_s, sizeof ref_s) == 0, "umat_ stress equals tr_material_update");
    CHECK(nstatv == ns + 1 && tr_umat_nstatv(NULL) == 0, "NSTATV = state length + 1");
    CHECK(memcmp(statev, ref_x, (size_t)ns * sizeof(double)) == 0,
          "umat_ STATEV equals the library state (zero STATEV initialised)");
    CHECK(statev[ns] == TR_OK, "umat_status slot %g", statev[ns]);
    CHECK(pnewdt == 1e30, "no cut requested: PNEWDT untouched (%g)", pnewdt);
    CHECK(temp == ref_x[slot(m, "temperature")], "TEMP written with the temperature");
    CHECK(sse > 0 && spd == 0, "SSE %g SPD %g", sse, spd);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++)
            CHECK(fabs(ddsdde[i + 6 * j] - ddsdde[j + 6 * i]) <= 1e-9 * ddsdde[0],
                  "DDSDDE symmetric (%d, %d)", i, j);
    /* Undamaged, tangent = 0: DDSDDE is the isotropic stiffness of the frozen state with
       K = J K_t (d mean sigma / d ln J) and G = G0 (tr bbar / 3) / J (d sigma_ij / d gamma_ij
       averaged over the three planes), by central differences of step 1e-6: truncation
       1e-12, round-off about 2e-10 of K, so 1e-8. SSE = W / rho0 to 1e-8 (the EOS table's
       accuracy in E). */
    {
        Undamaged u = undamaged(f1_row);
        CHECK(rel_close(ddsdde[0], u.bulk + 4.0 / 3.0 * u.shear, 1e-8), "DDSDDE(1,1) %.12e vs %.12e",
              ddsdde[0], u.bulk + 4.0 / 3.0 * u.shear);
        CHECK(rel_close(ddsdde[1], u.bulk - 2.0 / 3.0 * u.shear, 1e-8), "DDSDDE(2,1) %.12e vs %.12e",
              ddsdde[1], u.bulk - 2.0 / 3.0 * u.shear);
        CHECK(rel_close(ddsdde[3 + 6 * 3], u.shear, 1e-8), "DDSDDE(4,4) %.12e vs %.12e",
              ddsdde[21], u.shear);
        CHECK(rel_close(sse, u.stored_energy, 1e-8), "SSE %.12e vs W/rho0 = %.12e", sse,
              u.stored_energy);
    }
    CHECK(ddsdde[3] == 0 && ddsdde[3 + 6 * 4] == 0, "no normal-shear coupling");

    /* Every optional pointer NULL (the host passes only what is required). */
    {
        double s2[6] = {0}, x2[NSTATE_MAX] = {0}, d2[36];
        umat_(s2, x2, d2, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, &dtime,
              NULL, NULL, NULL, NULL, NULL, NULL, NULL, &ntens, &nstatv, props, &nprops, NULL,
              NULL, NULL, NULL, f0, f1, NULL, NULL, NULL, NULL, NULL, NULL, 0);
        CHECK(memcmp(s2, ref_s, sizeof s2) == 0, "umat_ with every optional pointer NULL");
    }
    /* Plane strain: NTENS = 4 (11, 22, 33, 12). */
    {
        int nshr1 = 1, ntens4 = 4;
        double s4[4] = {0}, x4[NSTATE_MAX] = {0}, d4[16], f[9], fr[9], rs[6],
               rx[NSTATE_MAX];
        diag(fr, 0.999, 1.0003, 1.0);
        fr[1] = 1e-4;
        fr[3] = 1e-4;
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) f[i + 3 * j] = fr[3 * i + j];
        umat_(s4, x4, d4, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, &dtime,
              NULL, NULL, NULL, NULL, NULL, &ndi, &nshr1, &ntens4, &nstatv, props, &nprops,
              NULL, NULL, NULL, NULL, f0, f, NULL, NULL, NULL, NULL, NULL, NULL, 0);
        tr_material_state_init(m, rx, (size_t)ns);
        tr_material_update(m, dtime, IDENT, fr, rs, rx, (size_t)ns, NULL);
        CHECK(memcmp(s4, rs, sizeof s4) == 0, "plane-strain umat_ stress");
        CHECK(rel_close(d4[3 + 4 * 3], undamaged(fr).shear, 1e-8) && d4[3] == 0,
              "plane-strain DDSDDE(4,4) %.12e vs %.12e", d4[15], undamaged(fr).shear);
    }
    /* Bad calls: stress and STATEV unchanged, PNEWDT lowered. */
    {
        double keep_s[6], keep_x[NSTATE_MAX], bad_props[NPROPS_MAX], g[9];
        int wrong = ns, short_props = nprops - 1, ndi2 = 2, nshr2 = 1, ntens3 = 3;
        memcpy(keep_s, stress, sizeof keep_s);
        memcpy(keep_x, statev, sizeof keep_x);
/* WANT: the code the umat_status slot receives, or 99 when the call cannot locate it
   (PROPS, NSTATV or the element are wrong) and it must stay as it was. */
#define UMAT_BAD(what, PROPS, NPROPS, NSTATV, NDI, NSHR, NTENS, DF1, WANT)                 \
    do {                                                                                   \
        pnewdt = 1.0;                                                                      \
        statev[ns] = 42.0;                                                                 \
        umat_(stress, statev, ddsdde, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, \
              NULL, &dtime, NULL, NULL, NULL, NULL, NULL, NDI, NSHR, NTENS, NSTATV, PROPS, \
              NPROPS, NULL, NULL, &pnewdt, NULL, f0, DF1, &noel, &npt, NULL, NULL, NULL,   \
              NULL, 0);                                                                    \
        CHECK(pnewdt <= 0.5, "%s: PNEWDT %g", what, pnewdt);                               \
        CHECK(memcmp(stress, keep_s, sizeof keep_s) == 0, "%s: stress untouched", what);   \
        CHECK(memcmp(statev, keep_x, (size_t)ns * sizeof(double)) == 0,                    \
              "%s: STATEV untouched", what);                                               \
        CHECK(statev[ns] == ((WANT) == 99 ? 42.0 : (double)(WANT)), "%s: umat_status %g",  \
              what, statev[ns]);                                                           \
    } while (0)
        /* NSTATV = the library's state length (no status slot) is refused. */
        UMAT_BAD("NSTATV without the status slot", props, &nprops, &wrong, &ndi, &nshr, &ntens,
                 f1, 99);
        UMAT_BAD("wrong NPROPS", props, &short_props, &nstatv, &ndi, &nshr, &ntens, f1, 99);
        UMAT_BAD("NULL PROPS", NULL, &nprops, &nstatv, &ndi, &nshr, &ntens, f1, 99);
        UMAT_BAD("plane stress", props, &nprops, &nstatv, &ndi2, &nshr2, &ntens3, f1, 99);
        /* No DFGRD1 and no STRAN/DSTRAN either. */
        UMAT_BAD("NULL DFGRD1 and STRAN", props, &nprops, &nstatv, &ndi, &nshr, &ntens, NULL,
                 TR_ERR_NULL_POINTER);
        memcpy(bad_props, props, sizeof bad_props);
        bad_props[prop("kappa1")] = 2.0;
        UMAT_BAD("invalid PROPS", bad_props, &nprops, &nstatv, &ndi, &nshr, &ntens, f1, 99);
        bad_props[prop("kappa1")] = NAN;
        UMAT_BAD("NaN in PROPS", bad_props, &nprops, &nstatv, &ndi, &nshr, &ntens, f1, 99);
        memcpy(bad_props, props, sizeof bad_props);
        bad_props[prop("voigt_order")] = 2.0;
        UMAT_BAD("voigt_order 2", bad_props, &nprops, &nstatv, &ndi, &nshr, &ntens, f1, 99);
        diag(g, -1, 1, 1);
        UMAT_BAD("det F1 < 0", props, &nprops, &nstatv, &ndi, &nshr, &ntens, g,
                 TR_ERR_NON_PHYSICAL);
        g[0] = NAN;
        UMAT_BAD("NaN in DFGRD1", props, &nprops, &nstatv, &ndi, &nshr, &ntens, g,
                 TR_ERR_NON_FINITE);
#undef UMAT_BAD
    }
    /* A cut-back request reaches PNEWDT. */
    {
        double cp[NPROPS_MAX], s2[6] = {0}, x2[NSTATE_MAX] = {0}, d2[36], f[9];
        memcpy(cp, props, sizeof cp);
        cp[prop("max_evaluations")] = 1;
        diag(f, 0.99, 1.0025, 1.0025);
        pnewdt = 1e30;
        umat_(s2, x2, d2, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, &dtime,
              NULL, NULL, NULL, NULL, NULL, &ndi, &nshr, &ntens, &nstatv, cp, &nprops, NULL,
              NULL, &pnewdt, NULL, f0, f, NULL, NULL, NULL, NULL, NULL, NULL, 0);
        CHECK(pnewdt < 1.0 && s2[0] < 0, "unreliable step lowers PNEWDT: %g", pnewdt);
        CHECK(x2[ns] == TR_UNRELIABLE, "unreliable step: umat_status %g", x2[ns]);
        /* CalculiX passes PNEWDT = -1 ("not set"): the request must still get through. */
        memset(x2, 0, sizeof x2);
        pnewdt = -1.0;
        umat_(s2, x2, d2, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, &dtime,
              NULL, NULL, NULL, NULL, NULL, &ndi, &nshr, &ntens, &nstatv, cp, &nprops, NULL,
              NULL, &pnewdt, NULL, f0, f, NULL, NULL, NULL, NULL, NULL, NULL, 0);
        CHECK(pnewdt > 0.0 && pnewdt < 1.0, "PNEWDT = -1 on entry is replaced: %g", pnewdt);
    }
    tr_material_free(m);
}

static void test_vumat(void) {
    enum { NBLK = 3 };
    TrMaterial *m = make("pyrex", NULL, 0);
    double props[NPROPS_MAX];
    int nblock = NBLK, ndir = 3, nshr = 3, nstatev = (int)tr_umat_nstatv(m);
    int nfieldv = 0, nprops = (int)tr_props_len(), lanneal = 0;
    size_t ns = tr_material_state_len(m), k, c;
    double dt = 1e-6, fo[NBLK * 9], fn[NBLK * 9], so[NBLK * 6] = {0}, xo[NBLK * NSTATE_MAX];
    double sn[NBLK * 6], xn[NBLK * NSTATE_MAX], eio[NBLK] = {0}, eeo[NBLK] = {0};
    double ein[NBLK], een[NBLK], rows[NBLK][9];
    /* VUMAT order of F: F11 F22 F33 F12 F23 F31 F21 F32 F13 -> row-major index. */
    const int fmap[9] = {0, 4, 8, 1, 5, 6, 3, 7, 2};
    /* VUMAT stress order 11 22 33 12 23 31 -> library Voigt index. */
    const int smap[6] = {0, 1, 2, 3, 5, 4};

    preset("pyrex", props);
    memset(xo, 0, sizeof xo);
    for (k = 0; k < NBLK; k++) {
        diag(rows[k], 1.0 - 0.001 * (double)(k + 1), 1.0 + 0.0002, 1.0 - 0.0001);
        rows[k][1] = 1e-4 * (double)k;  /* F12 */
        rows[k][5] = 2e-4;              /* F23 */
        rows[k][6] = -1e-4;             /* F31 */
        for (c = 0; c < 9; c++) {
            fo[k + NBLK * c] = IDENT[fmap[c]];
            fn[k + NBLK * c] = rows[k][fmap[c]];
        }
    }
    vumat_(&nblock, &ndir, &nshr, &nstatev, &nfieldv, &nprops, &lanneal, NULL, NULL, &dt, NULL,
           NULL, NULL, props, NULL, NULL, NULL, NULL, NULL, fo, NULL, so, xo, eio, eeo, NULL,
           NULL, fn, NULL, sn, xn, ein, een, 0);
    for (k = 0; k < NBLK; k++) {
        double rs[6], rx[NSTATE_MAX];
        int same = 1;
        TrStepInfo ri;
        tr_material_state_init(m, rx, ns);
        tr_material_update(m, dt, IDENT, rows[k], rs, rx, ns, &ri);
        for (c = 0; c < 6; c++) same &= sn[k + NBLK * c] == rs[smap[c]];
        CHECK(same, "vumat_ stress of point %zu (order 11 22 33 12 23 31)", k);
        same = 1;
        for (c = 0; c < ns; c++) same &= xn[k + NBLK * c] == rx[c];
        CHECK(same, "vumat_ state of point %zu", k);
        CHECK(xn[k + NBLK * ns] == TR_OK, "vumat_ umat_status of point %zu", k);
        /* enerInelasNew = enerInelasOld (0) + dissipation / rho0 and enerInternNew = stored +
           inelastic, the same arithmetic as the reference update's report: exact. */
        CHECK(een[k] == ri.dissipated_energy / props[prop("density")] &&
                  ein[k] == ri.stored_energy + een[k] && ein[k] > 0,
              "vumat_ energies %.17g %.17g vs the report's %.17g %.17g", ein[k], een[k],
              ri.stored_energy, ri.dissipated_energy);
    }
    /* A bad point keeps its old stress and state; the others are updated. */
    {
        double sn2[NBLK * 6], xn2[NBLK * NSTATE_MAX], fn2[NBLK * 9];
        memcpy(fn2, fn, sizeof fn2);
        fn2[1 + NBLK * 0] = NAN; /* F11 of point 1 */
        for (k = 0; k < NBLK * 6; k++) so[k] = 7.0;
        vumat_(&nblock, &ndir, &nshr, &nstatev, &nfieldv, &nprops, &lanneal, NULL, NULL, &dt,
               NULL, NULL, NULL, props, NULL, NULL, NULL, NULL, NULL, fo, NULL, so, xn, NULL,
               NULL, NULL, NULL, fn2, NULL, sn2, xn2, NULL, NULL, 0);
        for (c = 0; c < 6; c++) CHECK(sn2[1 + NBLK * c] == 7.0, "bad point keeps stressOld");
        for (c = 0; c < ns; c++) CHECK(xn2[1 + NBLK * c] == xn[1 + NBLK * c], "bad point keeps stateOld");
        CHECK(sn2[0] != 7.0 && sn2[2] != 7.0, "good points updated");
        CHECK(xn2[1 + NBLK * ns] == TR_ERR_NON_FINITE && xn2[NBLK * ns] == TR_OK &&
                  xn2[2 + NBLK * ns] == TR_OK,
              "vumat_ umat_status: %g for the bad point, %g %g for the others",
              xn2[1 + NBLK * ns], xn2[NBLK * ns], xn2[2 + NBLK * ns]);
    }
    /* Annealing resets stress and state. */
    {
        double sn3[NBLK * 6], xn3[NBLK * NSTATE_MAX], init[NSTATE_MAX];
        lanneal = 1;
        vumat_(&nblock, &ndir, &nshr, &nstatev, &nfieldv, &nprops, &lanneal, NULL, NULL, &dt,
               NULL, NULL, NULL, props, NULL, NULL, NULL, NULL, NULL, fo, NULL, sn, xn, NULL,
               NULL, NULL, NULL, fn, NULL, sn3, xn3, NULL, NULL, 0);
        tr_material_state_init(m, init, ns);
        CHECK(sn3[0] == 0 && sn3[NBLK * 6 - 1] == 0 && xn3[0] == init[0] &&
                  xn3[NBLK * (ns - 1)] == init[ns - 1],
              "annealing");
        lanneal = 0;
    }
    /* Wrong nstatev (the library's state length, no status slot): stateNew and stressNew
     * are not written. */
    {
        double sn4[NBLK * 6], xn4[NBLK * NSTATE_MAX];
        int wrong = nstatev - 1;
        for (k = 0; k < NBLK * 6; k++) sn4[k] = 9.0;
        vumat_(&nblock, &ndir, &nshr, &wrong, &nfieldv, &nprops, &lanneal, NULL, NULL, &dt,
               NULL, NULL, NULL, props, NULL, NULL, NULL, NULL, NULL, fo, NULL, sn, xn, NULL,
               NULL, NULL, NULL, fn, NULL, sn4, xn4, NULL, NULL, 0);
        CHECK(sn4[0] == 9.0 && sn4[NBLK * 6 - 1] == 9.0, "wrong nstatev writes nothing");
    }
    tr_material_free(m);
}

/* ------------------------------------------------------------------------------------- */
/* The UMAT boundary of a small-strain FE code (STRAN and DSTRAN only, NULL
 * DFGRD0, DFGRD1, PNEWDT, TEMP, DROT and CELENT, a one-character CMNAME), both Voigt orders,
 * the umat_status slot, the algorithmic tangent, abort_on_error and the message budget. */

/* Props of a preset with the boundary properties set. */
static void umat_props(const char *base, double *props, double voigt_order, double tangent) {
    preset(base, props);
    props[prop("voigt_order")] = voigt_order;
    props[prop("tangent")] = tangent;
}

/* umat_ as a small-strain code calls it: only STRAN and DSTRAN give the kinematics. */
static void umat_strain(double *s, double *x, double *d, const double *stran,
                        const double *dstran, double dtime, int ntens, int nstatv,
                        const double *props) {
    int ndi = 3, nshr = ntens - 3, nprops = (int)tr_props_len();
    char cmname = 'M';
    umat_(s, x, d, NULL, NULL, NULL, NULL, NULL, NULL, NULL, stran, dstran, NULL, &dtime, NULL,
          NULL, NULL, NULL, &cmname, &ndi, &nshr, &ntens, &nstatv, props, &nprops, NULL, NULL,
          NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, 1);
}

/* umat_ with deformation gradients (column-major) and no strains. */
static void umat_dfgrd(double *s, double *x, double *d, const double *f0, const double *f1,
                       double dtime, int nstatv, const double *props) {
    int ndi = 3, nshr = 3, ntens = 6, nprops = (int)tr_props_len();
    umat_(s, x, d, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, &dtime, NULL,
          NULL, NULL, NULL, NULL, &ndi, &nshr, &ntens, &nstatv, props, &nprops, NULL, NULL,
          NULL, NULL, f0, f1, NULL, NULL, NULL, NULL, NULL, NULL, 0);
}

/* F = I + eps of a strain in order 11 22 33 12 13 23 with engineering shears, row-major
 * (symmetric, so also column-major). */
static void small_strain_f(double *f, const double *e) {
    f[0] = 1 + e[0];
    f[4] = 1 + e[1];
    f[8] = 1 + e[2];
    f[1] = f[3] = 0.5 * e[3];
    f[2] = f[6] = 0.5 * e[4];
    f[5] = f[7] = 0.5 * e[5];
}

static double max_abs_diff(const double *a, const double *b, size_t n, double *scale) {
    double d = 0, s = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        if (fabs(a[i] - b[i]) > d) d = fabs(a[i] - b[i]);
        if (fabs(b[i]) > s) s = fabs(b[i]);
    }
    *scale = s;
    return d;
}

static void test_umat_strain_path(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    int ns = (int)tr_material_state_len(m), nstatv = (int)tr_umat_nstatv(m);
    double props[NPROPS_MAX], s1[6], s2[6], x1[NSTATE_MAX], x2[NSTATE_MAX], d1[36], d2[36];
    double f0[9], f1[9], e1[6], rs[6], rx[NSTATE_MAX], scale, diff;
    /* A 3-D strain with every shear, well inside the small-strain range. */
    const double stran[6] = {-1e-3, 2.5e-4, 2.4e-4, 2e-4, -1e-4, 6e-5};
    const double dstran[6] = {-2e-5, 5e-6, 5e-6, 1e-6, 0, -1e-6};
    double rho = basalt("density"), c0 = basalt("bulk_sound_speed"), g0 = basalt("shear_modulus");
    double k0 = rho * c0 * c0, lambda = k0 - 2 * g0 / 3;
    int i;

    umat_props("basalt", props, 0, 0);
    for (i = 0; i < 6; i++) e1[i] = stran[i] + dstran[i];
    memset(x1, 0, sizeof x1);
    memset(x2, 0, sizeof x2);
    umat_strain(s1, x1, d1, stran, dstran, 2e-5, 6, nstatv, props);
    CHECK(x1[ns] == TR_OK, "strain-only umat_: status %g", x1[ns]);
    /* The DFGRD path with the deformation gradients F = I + eps the strain-only path builds:
       the same stress, state and DDSDDE. */
    memcpy(f0, IDENT, sizeof f0);
    memcpy(f1, IDENT, sizeof f1);
    small_strain_f(f0, stran);
    small_strain_f(f1, e1);
    umat_dfgrd(s2, x2, d2, f0, f1, 2e-5, nstatv, props);
    diff = max_abs_diff(s1, s2, 6, &scale);
    CHECK(diff <= 1e-6 * scale, "strain-only vs DFGRD path: stress differs by %g of %g", diff,
          scale);
    diff = max_abs_diff(x1, x2, (size_t)ns, &scale);
    CHECK(diff <= 1e-6 * scale, "strain-only vs DFGRD path: state differs by %g", diff);
    diff = max_abs_diff(d1, d2, 36, &scale);
    CHECK(diff <= 1e-6 * scale, "strain-only vs DFGRD path: DDSDDE differs by %g", diff);
    tr_material_state_init(m, rx, (size_t)ns);
    tr_material_update(m, 2e-5, f0, f1, rs, rx, (size_t)ns, NULL);
    CHECK(memcmp(rs, s1, sizeof rs) == 0, "strain-only umat_ = tr_material_update(I + eps)");

    /* Small strain, no damage: Hooke's law, sigma = lambda tr(eps) I + 2 G eps (engineering
       shear: sigma_12 = G gamma_12), to the first order in the strain. */
    {
        const double z[6] = {0}, e[6] = {-1e-4, 3e-5, 2e-5, 4e-5, -2e-5, 1e-5};
        double tr = e[0] + e[1] + e[2], want[6];
        memset(x1, 0, sizeof x1);
        umat_strain(s1, x1, d1, z, e, 1e-4, 6, nstatv, props);
        for (i = 0; i < 3; i++) want[i] = lambda * tr + 2 * g0 * e[i];
        for (i = 3; i < 6; i++) want[i] = g0 * e[i];
        diff = max_abs_diff(s1, want, 6, &scale);
        CHECK(diff <= 0.01 * scale, "Hooke's law on the strain-only path: %g of %g", diff, scale);
        CHECK(x1[slot(m, "damage")] == 0, "no damage at 1e-4 strain");
    }
    /* Plane strain (NTENS = 4, 11 22 33 12) with the algorithmic tangent: the 3-D call with
       eps13 = eps23 = 0, its stress and the 4 x 4 block of its DDSDDE. */
    {
        const double e4[4] = {-1e-3, 2e-4, 0, 1e-4}, de4[4] = {-2e-5, 5e-6, 0, 1e-6};
        const double e6[6] = {-1e-3, 2e-4, 0, 1e-4, 0, 0}, de6[6] = {-2e-5, 5e-6, 0, 1e-6, 0, 0};
        double s4[4], d4[16], p1[NPROPS_MAX];
        int a, b, same = 1;
        umat_props("basalt", p1, 0, 1);
        memset(x1, 0, sizeof x1);
        memset(x2, 0, sizeof x2);
        umat_strain(s4, x1, d4, e4, de4, 2e-5, 4, nstatv, p1);
        umat_strain(s2, x2, d2, e6, de6, 2e-5, 6, nstatv, p1);
        for (a = 0; a < 4; a++) {
            same &= s4[a] == s2[a];
            for (b = 0; b < 4; b++) same &= d4[a + 4 * b] == d2[a + 6 * b];
        }
        CHECK(same && x1[ns] == TR_OK, "plane strain = 3-D with eps13 = eps23 = 0 (status %g)",
              x1[ns]);
    }
    /* A NaN strain: an error in the status slot, stress and state untouched, no PNEWDT. */
    {
        double bad[6], keep[NSTATE_MAX], ks[6];
        memcpy(bad, dstran, sizeof bad);
        bad[2] = NAN;
        memset(x1, 0, sizeof x1);
        umat_strain(s1, x1, d1, stran, dstran, 2e-5, 6, nstatv, props);
        memcpy(keep, x1, sizeof keep);
        memcpy(ks, s1, sizeof ks);
        umat_strain(s1, x1, d1, stran, bad, 2e-5, 6, nstatv, props);
        CHECK(x1[ns] == TR_ERR_NON_FINITE, "NaN DSTRAN: umat_status %g", x1[ns]);
        CHECK(memcmp(x1, keep, (size_t)ns * sizeof(double)) == 0 && memcmp(s1, ks, sizeof ks) == 0,
              "NaN DSTRAN: stress and state untouched");
        /* The next good call clears the status. */
        umat_strain(s1, x1, d1, stran, dstran, 2e-5, 6, nstatv, props);
        CHECK(x1[ns] == TR_OK, "status cleared by a good call: %g", x1[ns]);
    }
    tr_material_free(m);
}

static void test_umat_voigt_order(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    int nstatv = (int)tr_umat_nstatv(m), a, b, same_s = 1, same_d = 1;
    double p0[NPROPS_MAX], p1[NPROPS_MAX], s0[6], s1[6], x0[NSTATE_MAX], x1[NSTATE_MAX];
    double d0[36], d1[36];
    /* A damaging increment with every shear (13 and 23 different), so that both the stress
       and the algorithmic DDSDDE tell 13 from 23. */
    const double e[6] = {0, 0, 0, 0, 0, 0};
    const double de[6] = {-4e-3, 1e-3, 9e-4, 4e-4, -3e-4, 1e-4};
    /* The same strain in order 11 22 33 12 23 13. */
    const double e_1[6] = {0, 0, 0, 0, 0, 0};
    const double de_1[6] = {-4e-3, 1e-3, 9e-4, 4e-4, 1e-4, -3e-4};
    const int perm[6] = {0, 1, 2, 3, 5, 4};
    umat_props("basalt", p0, 0, 1);
    umat_props("basalt", p1, 1, 1);
    memset(x0, 0, sizeof x0);
    memset(x1, 0, sizeof x1);
    umat_strain(s0, x0, d0, e, de, 4e-3, 6, nstatv, p0);
    umat_strain(s1, x1, d1, e_1, de_1, 4e-3, 6, nstatv, p1);
    CHECK(x0[slot(m, "damage")] > 0, "the Voigt-order increment grows damage");
    CHECK(fabs(s0[4] - s0[5]) > 1e-3 * fabs(s0[4]), "sigma13 %g and sigma23 %g differ", s0[4],
          s0[5]);
    for (a = 0; a < 6; a++) {
        same_s &= s1[a] == s0[perm[a]];
        for (b = 0; b < 6; b++) same_d &= d1[a + 6 * b] == d0[perm[a] + 6 * perm[b]];
    }
    CHECK(same_s, "voigt_order = 1: STRESS in order 11 22 33 12 23 13");
    CHECK(same_d, "voigt_order = 1: DDSDDE in order 11 22 33 12 23 13");
    CHECK(memcmp(x0, x1, sizeof x0) == 0, "voigt_order changes nothing in the state");
    tr_material_free(m);
}

static void test_umat_tangent(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    int ns = (int)tr_material_state_len(m), nstatv = (int)tr_umat_nstatv(m), i, j;
    double p1[NPROPS_MAX], p0[NPROPS_MAX], s[6], x[NSTATE_MAX], d[36], d0[36];
    double rho = basalt("density"), c0 = basalt("bulk_sound_speed"), g0 = basalt("shear_modulus");
    double k0 = rho * c0 * c0;
    const double z[6] = {0};
    const double de[6] = {-4e-3, 1e-3, 9e-4, 4e-4, -3e-4, 1e-4};
    umat_props("basalt", p1, 0, 1);
    umat_props("basalt", p0, 0, 0);

    /* At rest, undamaged: the isotropic stiffness of K0 = rho0 C0^2 (the isentrope's modulus
       at rest, spec 23.1) and G0, engineering shear. */
    memset(x, 0, sizeof x);
    umat_strain(s, x, d, z, z, 1e-6, 6, nstatv, p1);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) {
            double want = i < 3 && j < 3 ? (i == j ? k0 + 4 * g0 / 3 : k0 - 2 * g0 / 3)
                                         : (i == j ? g0 : 0);
            CHECK(fabs(d[i + 6 * j] - want) <= 1e-4 * k0, "tangent = 1 at rest (%d, %d): %g vs %g",
                  i, j, d[i + 6 * j], want);
        }

    /* A damaging increment: DDSDDE is the derivative of the increment's stress in each
       strain direction, so a secant of two umat_ calls from the same start state (step 1e-6,
       100 times the tangent's own) agrees with its column. */
    memset(x, 0, sizeof x);
    umat_strain(s, x, d, z, de, 4e-3, 6, nstatv, p1);
    CHECK(x[ns] == TR_OK && x[slot(m, "damage")] > 0, "damaging increment (status %g)", x[ns]);
    for (j = 0; j < 6; j++) {
        double dp[6], dm[6], sp[6], sm[6], xp[NSTATE_MAX], xm[NSTATE_MAX], dd[36], h = 1e-6;
        double worst = 0, col = 0;
        memcpy(dp, de, sizeof dp);
        memcpy(dm, de, sizeof dm);
        dp[j] += h;
        dm[j] -= h;
        memset(xp, 0, sizeof xp);
        memset(xm, 0, sizeof xm);
        umat_strain(sp, xp, dd, z, dp, 4e-3, 6, nstatv, p1);
        umat_strain(sm, xm, dd, z, dm, 4e-3, 6, nstatv, p1);
        for (i = 0; i < 6; i++) {
            double secant = (sp[i] - sm[i]) / (2 * h);
            if (fabs(secant - d[i + 6 * j]) > worst) worst = fabs(secant - d[i + 6 * j]);
            if (fabs(d[i + 6 * j]) > col) col = fabs(d[i + 6 * j]);
        }
        CHECK(worst <= 0.02 * col, "DDSDDE column %d against a secant: %g of %g", j, worst, col);
    }
    /* The elastic tangent of the frozen state (tangent = 0) is isotropic; the algorithmic
       one of a damaging increment is not: damage growth couples the normal stresses to the
       shear strains. */
    memset(x, 0, sizeof x);
    umat_strain(s, x, d0, z, de, 4e-3, 6, nstatv, p0);
    CHECK(d0[0 + 6 * 3] == 0 && fabs(d[0 + 6 * 3]) > 1e-4 * d[0],
          "tangent 1 couples sigma11 to gamma12 (%g), tangent 0 does not (%g)", d[18], d0[18]);

    /* tr_material_update_tangent: the tangent of the DFGRD path, row-major, with the stress
       of tr_material_update. */
    {
        double f1[9], t[36], sr[6], xr[NSTATE_MAX], su[6], xu[NSTATE_MAX], du[36], keep[NSTATE_MAX];
        double st[6], xt[NSTATE_MAX];
        int same = 1, rc;
        TrStepInfo info;
        memcpy(f1, IDENT, sizeof f1);
        small_strain_f(f1, de);
        tr_material_state_init(m, xt, (size_t)ns);
        rc = tr_material_update_tangent(m, 4e-3, IDENT, f1, st, xt, (size_t)ns, t, &info);
        CHECK(rc == TR_OK && info.status == TR_OK, "tr_material_update_tangent: %d", rc);
        tr_material_state_init(m, xr, (size_t)ns);
        tr_material_update(m, 4e-3, IDENT, f1, sr, xr, (size_t)ns, NULL);
        CHECK(memcmp(sr, st, sizeof sr) == 0 && memcmp(xr, xt, (size_t)ns * sizeof(double)) == 0,
              "tr_material_update_tangent updates as tr_material_update");
        memset(xu, 0, sizeof xu);
        umat_dfgrd(su, xu, du, IDENT, f1, 4e-3, nstatv, p1);
        for (i = 0; i < 6; i++)
            for (j = 0; j < 6; j++) {
                /* umat_ adds the modulus floor (1e-6 of the undamaged isotropic stiffness). */
                double floor = i < 3 && j < 3 ? (i == j ? k0 + 4 * g0 / 3 : k0 - 2 * g0 / 3)
                                              : (i == j ? g0 : 0);
                same &= fabs(du[i + 6 * j] - (t[6 * i + j] + 1e-6 * floor)) <= 1e-9 * k0;
            }
        CHECK(same, "umat_ DDSDDE (DFGRD path, tangent = 1) = tr_material_update_tangent");
        /* Errors: nothing written. */
        tr_material_state_init(m, xt, (size_t)ns);
        memcpy(keep, xt, sizeof keep);
        memset(st, 0, sizeof st);
        rc = tr_material_update_tangent(m, 4e-3, IDENT, f1, st, xt, (size_t)ns, NULL, &info);
        CHECK(rc == TR_ERR_NULL_POINTER && info.status == TR_ERR_NULL_POINTER &&
                  strstr(info.message, "tangent") != NULL,
              "NULL tangent: %d %s", rc, info.message);
        rc = tr_material_update_tangent(m, 4e-3, IDENT, f1, st, xt, (size_t)ns, xt, &info);
        CHECK(rc == TR_ERR_INVALID_ARGUMENT, "tangent overlapping the state: %d", rc);
        CHECK(memcmp(keep, xt, (size_t)ns * sizeof(double)) == 0 && st[0] == 0,
              "failed tangent calls write nothing");
    }
    tr_material_free(m);
}

/* abort_on_error = 1: the message, then the process stops with status 1 (the XIT
   convention). Run in a child process, its stderr in a temporary file. */
static void test_umat_abort(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    int nstatv = (int)tr_umat_nstatv(m), status = 0;
    double props[NPROPS_MAX];
    FILE *err = tmpfile();
    pid_t pid;
    umat_props("basalt", props, 0, 0);
    props[prop("abort_on_error")] = 1;
    CHECK(err != NULL, "tmpfile");
    if (!err) return;
    fflush(stdout);
    pid = fork();
    if (pid == 0) {
        double s[6], x[NSTATE_MAX] = {0}, d[36], bad[6] = {NAN, 0, 0, 0, 0, 0};
        const double z[6] = {0};
        dup2(fileno(err), 2);
        umat_strain(s, x, d, z, bad, 1e-6, 6, nstatv, props);
        _exit(0); /* not reached when umat_ stops the process */
    }
    CHECK(pid > 0 && waitpid(pid, &status, 0) == pid, "fork and wait");
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 1,
          "abort_on_error = 1 stops the process with status 1 (status %d)", status);
    {
        char text[1024] = {0};
        size_t n;
        rewind(err);
        n = fread(text, 1, sizeof text - 1, err);
        text[n] = '\0';
        CHECK(strstr(text, "umat_") != NULL && strstr(text, "finite") != NULL &&
                  strstr(text, "abort_on_error") != NULL,
              "abort message: `%s`", text);
    }
    fclose(err);
    tr_material_free(m);
}

/* More errors than the per-process message budget: tests/c_abi.rs counts the lines on
   stderr (at most TR's budget, then one line saying further messages are suppressed). */
static void test_message_budget(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    int nstatv = (int)tr_umat_nstatv(m), ns = (int)tr_material_state_len(m), k, all = 1;
    double props[NPROPS_MAX], s[6], x[NSTATE_MAX] = {0}, d[36], bad[6] = {0, NAN, 0, 0, 0, 0};
    const double z[6] = {0};
    umat_props("basalt", props, 0, 0);
    for (k = 0; k < 150; k++) {
        umat_strain(s, x, d, z, bad, 1e-6, 6, nstatv, props);
        all &= x[ns] == TR_ERR_NON_FINITE;
    }
    CHECK(all, "every suppressed error still reaches the status slot");
    tr_material_free(m);
}

/* ------------------------------------------------------------------------------------- */
/* Uniaxial stress driven in C: axial Hencky strain at a constant rate, both lateral
 * stresses iterated to zero (secant) with the state frozen at the start of the step. Like
 * any host, it honours the step-cut factor: a step reported unreliable (or failing) is
 * redone in 2^level pieces, and the pieces coarsen again as they succeed. */

typedef struct {
    double peak;            /* largest -sigma11 [Pa] */
    double strain_at_peak;  /* axial strain magnitude at the peak */
    double first_slope;     /* -sigma11 / strain after the first step [Pa] */
    int steps;
    int unreliable;
    double worst_residual;  /* largest |sigma22| / |sigma11| of an accepted piece */
    int status;
} Uniaxial;

static void hencky(double *f, double axial, double lateral) {
    diag(f, exp(axial), exp(lateral), exp(lateral));
}

/* Returned by lateral_solve when no lateral strain within 0.2 of the guess zeroes sigma22
 * (the driver then cuts the step like any failed increment). */
#define NO_BRACKET (-100)

/* One evaluation of the lateral residual sigma22 at lateral strain l (state frozen). */
static int lateral_eval(const TrMaterial *m, double dt, const double *fn, const double *state,
                        double *trial, double axial, double l, double *f, double *s,
                        TrStepInfo *info) {
    size_t ns = tr_material_state_len(m);
    memcpy(trial, state, ns * sizeof(double));
    hencky(f, axial, l);
    return tr_material_update(m, dt, fn, f, s, trial, ns, info);
}

/* Solves sigma22 = sigma33 = 0 for the lateral strain at the given axial strain (sigma22
 * grows with the lateral strain): a bracket found by doubling steps from the guess, then
 * Illinois regula falsi to 1e-9 of the axial stress or a bracket of 1e-15. Leaves the end
 * state in trial, the stress in s and the report in info (all from the returned strain). */
static int lateral_solve(const TrMaterial *m, double dt, const double *fn, const double *state,
                         double *trial, double axial, double guess, double *lateral, double *f,
                         double *s, TrStepInfo *info, double *residual) {
    double a = guess, b, c, fa, fb, fc, step = 1e-7, dir;
    int rc, it, side = 0;
    rc = lateral_eval(m, dt, fn, state, trial, axial, a, f, s, info);
    if (rc < 0) return rc;
    fa = s[1];
    c = a;
    fc = fa;
    if (fabs(fc) > 1e-9 * fmax(fabs(s[0]), 1e6)) {
        dir = fa > 0 ? -1.0 : 1.0;
        for (it = 0;; it++) {
            b = a + dir * step;
            rc = lateral_eval(m, dt, fn, state, trial, axial, b, f, s, info);
            if (rc < 0) return rc;
            fb = s[1];
            c = b;
            fc = fb;
            if (fb == 0 || (fb > 0) != (fa > 0)) break;
            if (it == 20) return NO_BRACKET; /* lateral strain moved by 0.2: give up */
            a = b;
            fa = fb;
            step *= 2;
        }
        for (it = 0; it < 200; it++) {
            if (fabs(fc) <= 1e-9 * fmax(fabs(s[0]), 1e6) || fabs(b - a) <= 1e-15) break;
            c = (a * fb - b * fa) / (fb - fa);
            rc = lateral_eval(m, dt, fn, state, trial, axial, c, f, s, info);
            if (rc < 0) return rc;
            fc = s[1];
            if ((fc > 0) == (fb > 0)) {
                b = c;
                fb = fc;
                if (side == -1) fa /= 2;
                side = -1;
            } else {
                a = c;
                fa = fc;
                if (side == 1) fb /= 2;
                side = 1;
            }
        }
    }
    *lateral = c;
    *residual = fabs(fc) / fmax(fabs(s[0]), 1e6);
    return rc;
}

static Uniaxial uniaxial_stress(const TrMaterial *m, double rate, double de, double max_strain,
                                double stop_fraction) {
    Uniaxial u = {0, 0, 0, 0, 0, 0, TR_OK};
    size_t ns = tr_material_state_len(m), i_failed = slot(m, "failed");
    double state[NSTATE_MAX], trial[NSTATE_MAX], fn[9], f[9], s[6];
    double dt = de / rate, t = 0, lat = 0, lat_prev = 0;
    int steps = (int)ceil(max_strain / de), step = 0;
    unsigned level = 0, done = 0;
    TrStepInfo info;

    tr_material_state_init(m, state, ns);
    memcpy(fn, IDENT, sizeof fn);
    while (step < steps) {
        unsigned pieces = 1u << level;
        double h = dt / pieces, axial = -rate * (t + h), b;
        double residual = 0;
        int rc = lateral_solve(m, h, fn, state, trial, axial, lat + (lat - lat_prev), &b, f, s,
                               &info, &residual);
        if (rc < 0 && level < 20) {
            level++;
            done *= 2;
            continue;
        }
        if (rc < 0) {
            u.status = rc;
            return u;
        }
        if (rc == TR_UNRELIABLE && level < 20) {
            unsigned cut = (unsigned)fmax(1.0, ceil(log2(1.0 / fmax(info.pnewdt, 0.1))));
            u.unreliable++;
            level += cut;
            done <<= cut;
            continue;
        }
        if (residual > u.worst_residual) u.worst_residual = residual;
        memcpy(state, trial, ns * sizeof(double));
        memcpy(fn, f, sizeof fn);
        lat_prev = lat;
        lat = b;
        t += h;
        done++;
        if (done == pieces) {
            step++;
            level = 0;
            done = 0;
        } else if (done % 2 == 0 && level > 0) {
            level--;
            done /= 2;
        }
        if (done == 0 && step % 10 == 0) printf("uniaxial_curve = %.17g %.17g\n", -axial, -s[0]);
        if (u.steps == 0) u.first_slope = s[0] / axial;
        u.steps++;
        if (-s[0] > u.peak) {
            u.peak = -s[0];
            u.strain_at_peak = -axial;
        }
        if ((i_failed != (size_t)-1 && state[i_failed] != 0) || -s[0] < stop_fraction * u.peak)
            break;
    }
    return u;
}

static void test_uniaxial_stress(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    double rho = basalt("density"), c0 = basalt("bulk_sound_speed"), g0 = basalt("shear_modulus");
    double k0 = rho * c0 * c0, young = 9 * k0 * g0 / (3 * k0 + g0);
    /* The settings of uniaxial_options() in tests/c_abi.rs: rate 1/s, increment 2e-5, up to 5 %,
       stop at half the peak. */
    Uniaxial u = uniaxial_stress(m, 1.0, 2e-5, 0.05, 0.5);
    CHECK(u.status == TR_OK, "uniaxial driver: %s", tr_status_str(u.status));
    /* The first step's secant -sigma11 / strain at strain 2e-5 is E up to the response's
       quadratic terms, O(strain) with a coefficient of a few: 1e-4 (5 times the strain). */
    CHECK(fabs(u.first_slope / young - 1) < 1e-4, "initial slope %.10g vs E = %.10g", u.first_slope,
          young);
    /* Brittle: a peak, then softening to half of it, well before 5 % strain. */
    CHECK(u.peak > 1e8 && u.peak < 1e10, "peak %g Pa", u.peak);
    CHECK(u.strain_at_peak < 0.05 && u.steps > 10, "a peak inside the path (%d steps)", u.steps);
    printf("uniaxial_peak_pa = %.17g\n", u.peak);
    printf("uniaxial_strain_at_peak = %.17g\n", u.strain_at_peak);
    printf("uniaxial_unreliable_steps = %d\n", u.unreliable);
    printf("uniaxial_pieces = %d\n", u.steps);
    printf("uniaxial_worst_lateral_residual = %g\n", u.worst_residual);
    /* Near the peak one increment's damage jumps with the lateral strain (the adaptive
     * sub-stepping of a run-away, MODEL_SPEC 23.5): where sigma22 has no root the bracket
     * closes on the jump, which stays a few per cent of the axial stress. */
    CHECK(u.worst_residual < 0.05, "lateral stress held at zero (worst %g)", u.worst_residual);
    tr_material_free(m);
}

/* ------------------------------------------------------------------------------------- */
/* One material, several threads: same results as serial. */

#define THREADS 8
#define THREAD_STEPS 150

typedef struct {
    const TrMaterial *m;
    int id;
    double stress[6];
    double state[NSTATE_MAX];
    int status;
} Job;

static void *run_job(void *arg) {
    Job *j = (Job *)arg;
    size_t ns = tr_material_state_len(j->m);
    double fn[9], f[9];
    int n;
    tr_material_state_init(j->m, j->state, ns);
    memcpy(fn, IDENT, sizeof fn);
    j->status = TR_OK;
    for (n = 1; n <= THREAD_STEPS; n++) {
        double e = 4e-5 * n * (1.0 + 0.1 * j->id);
        int rc;
        diag(f, 1 - e, 1 + 0.25 * e, 1 + 0.25 * e);
        rc = tr_material_update(j->m, 1e-6, fn, f, j->stress, j->state, ns, NULL);
        if (rc < 0) {
            j->status = rc;
            break;
        }
        memcpy(fn, f, sizeof fn);
    }
    return NULL;
}

static void test_threads(void) {
    TrMaterial *m = make("basalt", NULL, 0);
    size_t ns = tr_material_state_len(m);
    static Job par[THREADS], ser[THREADS];
    pthread_t th[THREADS];
    int i;
    for (i = 0; i < THREADS; i++) {
        ser[i].m = m;
        ser[i].id = i;
        run_job(&ser[i]);
        par[i].m = m;
        par[i].id = i;
    }
    for (i = 0; i < THREADS; i++)
        CHECK(pthread_create(&th[i], NULL, run_job, &par[i]) == 0, "pthread_create %d", i);
    for (i = 0; i < THREADS; i++) pthread_join(th[i], NULL);
    for (i = 0; i < THREADS; i++) {
        CHECK(par[i].status == TR_OK && ser[i].status == TR_OK, "thread %d status %d", i,
              par[i].status);
        CHECK(memcmp(par[i].stress, ser[i].stress, sizeof par[i].stress) == 0 &&
                  memcmp(par[i].state, ser[i].state, ns * sizeof(double)) == 0,
              "thread %d equals serial", i);
    }
    CHECK(ser[THREADS - 1].state[slot(m, "damage")] > 0, "the threaded path grows damage");
    tr_material_free(m);
}

int main(void) {
    test_library();
    test_properties();
    test_material_new();
    test_state();
    test_update();
    test_bad_updates();
    test_batch();
    test_large_batch();
    test_umat();
    test_vumat();
    test_umat_strain_path();
    test_umat_voigt_order();
    test_umat_tangent();
    test_umat_abort();
    test_message_budget();
    test_uniaxial_stress();
    test_threads();
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
