#!/usr/bin/env bash
# CalculiX, a finite-element code not written here, calling the library's umat_.
#
# Debian's packaged ccx cannot load an external user material, so this script fetches
# Debian's own CalculiX source with `apt-get source calculix-ccx` through a private apt
# configuration (a deb-src entry under the cache directory; the system's sources are left
# alone), which applies Debian's patches, builds it with -DCALCULIX_EXTERNAL_BEHAVIOURS_SUPPORT
# (and -ldl, -fallow-argument-mismatch), and caches the build. A material named
# @ABAQUS_<NAME> makes that ccx dlopen lib<NAME>.so and call its umat_; here
# <NAME> = TONGERAMESH, a link to libtonge_ramesh.so.
#
# Decks (no NLGEOM: ccx then passes the deformation gradient to the UMAT and takes its
# stress as the small-strain stress, so the printed stress is exactly the library's Cauchy
# stress):
#   1. one C3D8 element in uniaxial compression (symmetry planes, free lateral faces) at an
#      axial strain rate of 1/s through the elastic range and into damage (to 0.55 %, short
#      of the peak: see EMAX), checked against the library's own single-point driver
#      (`brittle point`) on the same strain path;
#   2. a 3x3x3 cube of C3D8 elements on the same path: homogeneous, and equal to deck 1;
#   3. the stock ccx with its built-in *ELASTIC material against the external-material ccx
#      with the library (damage off, linear EOS, no heating) on one small increment;
#   4. deck 1 with the algorithmic tangent (tangent = 1) through the peak to EPAST: ccx's
#      Newton converges past it (with the default elastic tangent of the current state it
#      stops converging near 0.55 %), and the curve up to the peak is the driver's.
# *DEPVAR is tr_umat_nstatv (the library's state and the umat_status slot) and
# *USER MATERIAL's CONSTANTS tr_props_len, both written by tr_ccx_props.
#
# Prints one line per check and `N passed, N failed`; exits non-zero when a check fails.
# Every comparison also checks that it compared enough rows (a maximum over no rows is 0).
# scripts/test runs this unless TR_SKIP_CALCULIX=1 is set explicitly.
# Environment: TR_CALCULIX_CACHE (cache directory), CARGO_TARGET_DIR, TR_KEEP=1 keeps the
# work directory.
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
CACHE="${TR_CALCULIX_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/tonge_ramesh/calculix}"
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
LIB_DIR="$TARGET_DIR/release"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/tr-calculix.XXXXXX")"
if [ "${TR_KEEP:-0}" = 1 ]; then
  echo "calculix: work directory $WORK"
else
  trap 'rm -rf "$WORK"' EXIT
fi

passed=0
failed=0
# check NAME OK DETAIL: OK is 1 or 0 (computed by awk).
check() {
  if [ "$2" = 1 ]; then
    passed=$((passed + 1))
    echo "ok   $1 ($3)"
  else
    failed=$((failed + 1))
    echo "FAIL $1 ($3)"
  fi
}

log() { echo "calculix: $*"; }

# --- 1. Packages ---------------------------------------------------------------------------
need=()
for p in gfortran gcc make libarpack2-dev libspooles-dev liblapack-dev libblas-dev dpkg-dev calculix-ccx; do
  dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  log "installing ${need[*]}"
  if [ "$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}"
fi
STOCK_CCX="$(command -v ccx)"

# --- 2. Debian's CalculiX source, through a private apt configuration -----------------------
mkdir -p "$CACHE/apt/lists/partial" "$CACHE/apt/cache/archives/partial" "$CACHE/apt/etc" "$CACHE/src" "$CACHE/bin"
if ! ls -d "$CACHE"/src/calculix-ccx-*/ccx_*/src >/dev/null 2>&1; then
  # The deb-src entry mirrors the system's own Debian source (same URI, suite, keyring).
  uri="$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)"
  suite="$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")"
  echo "deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] ${uri:-http://deb.debian.org/debian} $suite main" \
    >"$CACHE/apt/etc/sources.list"
  APT_OPTS=(-o "Dir::Etc::SourceList=$CACHE/apt/etc/sources.list" -o "Dir::Etc::SourceParts=/nonexistent"
    -o "Dir::State::Lists=$CACHE/apt/lists" -o "Dir::Cache=$CACHE/apt/cache" -o "APT::Sandbox::User=root")
  log "fetching Debian's calculix-ccx source"
  apt-get "${APT_OPTS[@]}" update -qq
  (cd "$CACHE/src" && apt-get "${APT_OPTS[@]}" source calculix-ccx)
fi
SRC="$(ls -d "$CACHE"/src/calculix-ccx-*/ccx_*/src | head -n 1)"
VERSION="$(basename "$(dirname "$SRC")" | sed 's/^ccx_//')"

# --- 3. Build with external behaviours (cached) ---------------------------------------------
CFLAGS_CCX="-w -O2 -I/usr/include/spooles -DARCH=\"Linux\" -DSPOOLES -DARPACK -DMATRIXSTORAGE -DUSE_MT=1 -DCALCULIX_EXTERNAL_BEHAVIOURS_SUPPORT"
FFLAGS_CCX="-w -O2 -fallow-argument-mismatch"
LIBS_CCX="-lspooles -lpthread -larpack -llapack -lblas -lm -lc -ldl"
STAMP="$VERSION|$CFLAGS_CCX|$FFLAGS_CCX|$LIBS_CCX"
EXT_CCX="$CACHE/bin/ccx_ext"
if [ ! -x "$EXT_CCX" ] || [ "$(cat "$CACHE/bin/stamp" 2>/dev/null)" != "$STAMP" ]; then
  log "building ccx $VERSION with external behaviours (once; cached in $CACHE)"
  make -C "$SRC" -j"$(nproc)" CFLAGS="$CFLAGS_CCX" FFLAGS="$FFLAGS_CCX" LIBS="$LIBS_CCX" \
    >"$CACHE/build.log" 2>&1 || { tail -30 "$CACHE/build.log"; exit 1; }
  cp "$SRC/ccx_$VERSION" "$EXT_CCX"
  echo "$STAMP" >"$CACHE/bin/stamp"
fi

# --- 4. The library, its driver and the property helper --------------------------------------
(cd "$ROOT" && cargo build --release --lib -p tonge-ramesh -q && cargo build --release -p brittle --bins -q)
BRITTLE="$LIB_DIR/brittle"
cc -std=c99 -Wall -Wextra -I"$ROOT/include" "$ROOT/tests/clients/calculix/tr_ccx_props.c" \
  -L"$LIB_DIR" -ltonge_ramesh -Wl,-rpath,"$LIB_DIR" -Wl,--disable-new-dtags -o "$WORK/tr_ccx_props"
ln -sf "$LIB_DIR/libtonge_ramesh.so" "$WORK/libTONGERAMESH.so"
MAT="@ABAQUS_TONGERAMESH"

# --- 5. Decks ---------------------------------------------------------------------------------
L=0.01      # cube side [m]
RATE=1.0    # axial strain rate [1/s]
# Final axial (engineering) strain of decks 1 and 2, with the default tangent (0, the
# elastic tangent of the current state): well into damage (D ~ 7e-3), short of the peak,
# where ccx's Newton on that tangent stops converging and cuts the increment to its minimum.
EMAX=0.0055
# Deck 4, with the algorithmic tangent (tangent = 1): past the peak (about 0.6 %).
EPAST=0.008
INC=2e-5    # time increment [s] = strain increment at 1/s, as the driver's default

# mesh N: nodes and C3D8 elements of an N x N x N cube of side L, with node sets.
mesh() {
  awk -v n="$1" -v L="$L" 'BEGIN {
    m = n + 1; h = L / n
    print "*NODE"
    for (k = 0; k <= n; k++) for (j = 0; j <= n; j++) for (i = 0; i <= n; i++)
      printf "%d, %.10g, %.10g, %.10g\n", 1 + i + m * j + m * m * k, i * h, j * h, k * h
    print "*ELEMENT, TYPE=C3D8, ELSET=EALL"
    e = 0
    for (k = 0; k < n; k++) for (j = 0; j < n; j++) for (i = 0; i < n; i++) {
      a = 1 + i + m * j + m * m * k
      printf "%d, %d, %d, %d, %d, %d, %d, %d, %d\n", ++e, a, a + 1, a + 1 + m, a + m,
        a + m * m, a + 1 + m * m, a + 1 + m + m * m, a + m + m * m
    }
    split("NX0 NY0 NZ0 NTOP", names, " ")
    for (s = 1; s <= 4; s++) {
      print "*NSET, NSET=" names[s]
      for (k = 0; k <= n; k++) for (j = 0; j <= n; j++) for (i = 0; i <= n; i++)
        if ((s == 1 && i == 0) || (s == 2 && j == 0) || (s == 3 && k == 0) || (s == 4 && k == n))
          print 1 + i + m * j + m * m * k
    }
  }'
}

# deck N MATERIAL_CARDS SECTION_MATERIAL STRAIN TIME INITIAL_INC MAX_INC PRINT_EVERY
deck() {
  local n="$1" cards="$2" name="$3" strain="$4" period="$5" inc0="$6" incmax="$7" every="$8"
  cat <<EOF
*HEADING
Tonge-Ramesh client check: ${n}x${n}x${n} C3D8 cube in uniaxial compression
EOF
  mesh "$n"
  cat <<EOF
$cards
*SOLID SECTION, ELSET=EALL, MATERIAL=$name
*BOUNDARY
NX0, 1, 1
NY0, 2, 2
NZ0, 3, 3
*STEP, INC=100000
*STATIC
$inc0, $period, 1e-12, $incmax
*BOUNDARY
NTOP, 3, 3, $(awk -v L="$L" -v e="$strain" 'BEGIN { printf "%.10g", -L * e }')
*EL PRINT, ELSET=EALL, FREQUENCY=$every
S
*EL PRINT, ELSET=EALL, FREQUENCY=$every
SDV
*NODE PRINT, NSET=NTOP, FREQUENCY=$every
U
*END STEP
EOF
}

# run CCX JOB: runs a deck in $WORK, fails loudly when ccx does not finish it.
run() {
  local ccx="$1" job="$2"
  (cd "$WORK" && LD_LIBRARY_PATH="$WORK" "$ccx" -i "$job" >"$job.log" 2>&1) || true
  if ! grep -q "Job finished" "$WORK/$job.log" || grep -q "\*ERROR" "$WORK/$job.log"; then
    tail -20 "$WORK/$job.log"
    check "ccx ran $job" 0 "see above"
    return 1
  fi
  check "ccx ran $job" 1 "$(basename "$ccx")"
}

# table JOB: one line per printed time: time, uz of the top, mean s33, max |s33 - mean|,
# max |s11|, max |s22|, mean damage (SDV slot $DSLOT), max |ux| of the top.
table() {
  awk -v ds="$DSLOT" '
    /displacements \(vx,vy,vz\)/ { mode = "u"; t = $NF; next }
    /stresses \(elem, integ.pnt./ { mode = "s"; t = $NF; next }
    /internal state variables/ { mode = "v"; t = $NF; next }
    NF == 0 { next }
    mode == "u" && NF == 4 { uz[t] = $4; T[t] = 1; x = $2 < 0 ? -$2 : $2; if (x > ux[t]) ux[t] = x }
    mode == "s" && NF == 8 { k = ++ns[t]; s33[t, k] = $5; s11[t, k] = $3; s22[t, k] = $4 }
    mode == "v" && NF >= ds + 2 && $1 ~ /^[0-9]+$/ { nd[t]++; d[t] += $(ds + 2) }
    END {
      for (t in T) {
        m = 0; for (k = 1; k <= ns[t]; k++) m += s33[t, k]; m /= ns[t]
        dev = 0; a = 0; b = 0
        for (k = 1; k <= ns[t]; k++) {
          x = s33[t, k] - m; if (x < 0) x = -x; if (x > dev) dev = x
          x = s11[t, k]; if (x < 0) x = -x; if (x > a) a = x
          x = s22[t, k]; if (x < 0) x = -x; if (x > b) b = x
        }
        printf "%.10e %.10e %.10e %.10e %.10e %.10e %.10e %.10e\n", t, uz[t], m, dev, a, b, (nd[t] ? d[t] / nd[t] : 0), ux[t]
      }
    }' "$WORK/$1.dat" | sort -g >"$WORK/$1.table"
}

DSLOT="$("$WORK/tr_ccx_props" slot damage basalt)"
CARDS="$("$WORK/tr_ccx_props" material "$MAT" basalt)"
PERIOD="$(awk -v e="$EMAX" -v r="$RATE" 'BEGIN { printf "%.10g", e / r }')"

deck 1 "$CARDS" "$MAT" "$EMAX" "$PERIOD" "$INC" "$INC" 5 >"$WORK/element.inp"
deck 3 "$CARDS" "$MAT" "$EMAX" "$PERIOD" "$INC" "$INC" 5 >"$WORK/cube.inp"

# The library's own driver on the same path: uniaxial stress at 1/s, same increment.
"$BRITTLE" point --material basalt --path uniaxial-stress --rate "$RATE" \
  --strain-increment "$INC" --max-strain "$(awk -v e="$EMAX" 'BEGIN { printf "%.10g", -log(1 - e) }')" \
  --csv "$WORK/driver.csv" >"$WORK/driver.log"

# compare JOB: the ccx curve against the driver's at the same axial Hencky strain.
compare() {
  local job="$1"
  # the driver's CSV: a `#` line on the sign convention, the column names, then rows
  grep -v '^#' "$WORK/driver.csv" | tail -n +2 | tr ',' ' ' >"$WORK/driver.txt"
  awk -v L="$L" -v job="$job" '
    # tension positive: compression has negative strain and stress
    FNR == NR { n++; e[n] = -$2; s[n] = -$3; next }
    {
      t = $1; strain = -log(1 + $2 / L); c = -$3
      if (strain <= e[1] || strain >= e[n]) next
      for (i = 2; i <= n && e[i] < strain; i++);
      ref = s[i - 1] + (s[i] - s[i - 1]) * (strain - e[i - 1]) / (e[i] - e[i - 1])
      rel = (c - ref) / ref; if (rel < 0) rel = -rel
      # elastic (no damage yet) and damaging
      if ($7 == 0) { nel++; if (rel > el) el = rel } else { ndm++; if (rel > dm) dm = rel }
      lat = ($5 > $6 ? $5 : $6) / (c > 1 ? c : 1); if (lat > latmax) latmax = lat
      dmg = $7
    }
    END {
      printf "elastic_rel %.4e\ndamage_rel %.4e\nlateral %.4e\nfinal_damage %.4e\n", el, dm, latmax, dmg
      printf "elastic_rows %d\ndamage_rows %d\n", nel, ndm
    }' "$WORK/driver.txt" "$WORK/$job.table" >"$WORK/$job.cmp"
}

# val JOB KEY
val() { awk -v k="$2" '$1 == k { print $2 }' "$WORK/$1.cmp"; }
# le A B: 1 when A <= B
le() { awk -v a="$1" -v b="$2" 'BEGIN { print (a + 0 <= b + 0) ? 1 : 0 }'; }
# rows JOB KIND MIN: a comparison over no rows proves nothing, so each compared range must
# hold at least MIN rows of the ccx table (a "max difference" over zero rows is 0 and would
# pass). Decks 1, 2 and 4 print every 5 increments of 2e-5, a row per 1e-4 of strain: damage
# starts near 0.11 % (the 1 mm flaws' onset, 80 MPa, MODEL_SPEC 17.7, over E0), so about 10
# elastic rows come before it and more than 40 damaging rows after it up to EMAX or the peak.
rows() {
  local n
  n="$(val "$1" "$2_rows")"
  check "$1: $2 range compared over enough rows" "$(awk -v n="${n:-0}" -v m="$3" 'BEGIN { print (n + 0 >= m + 0) ? 1 : 0 }')" \
    "${n:-0} rows, at least $3"
}

for job in element cube; do
  run "$EXT_CCX" "$job" || continue
  table "$job"
  compare "$job"
  rows "$job" elastic 5
  rows "$job" damage 30
  # Tolerances: ccx prints 7 significant digits (5e-7) and stops Newton on its residual
  # control, which leaves lateral stresses of about 1e-5 of the axial on the free faces (the
  # lateral check below). Elastic: 1e-6, the printing plus that residual. Damaging: 1e-4, the
  # same lateral residual shifting the crack driving stress, amplified by the growth law's
  # sensitivity near K_IC (a factor of a few).
  check "$job: elastic range matches the driver" "$(le "$(val "$job" elastic_rel)" 1e-6)" \
    "max relative difference $(val "$job" elastic_rel)"
  check "$job: damaging range matches the driver" "$(le "$(val "$job" damage_rel)" 1e-4)" \
    "max relative difference $(val "$job" damage_rel)"
  check "$job: lateral faces stay free" "$(le "$(val "$job" lateral)" 1e-3)" \
    "max |s11|, |s22| / |s33| = $(val "$job" lateral)"
  check "$job: the path goes into damage" "$(awk -v d="$(val "$job" final_damage)" 'BEGIN { print (d > 1e-3) ? 1 : 0 }')" \
    "final damage $(val "$job" final_damage)"
done
# A homogeneous deformation: the 27 elements agree with each other and with the single
# element to the printing (5e-7) and Newton's residual: 1e-5.
if [ -s "$WORK/cube.table" ]; then
  read -r homog nh <<<"$(awk '{ c = -$3; if (c > 0) { n++; r = $4 / c; if (r > m) m = r } } END { printf "%.4e %d", m, n }' "$WORK/cube.table")"
  check "cube: homogeneous" "$(awk -v h="$homog" -v n="$nh" 'BEGIN { print (h + 0 <= 1e-5 && n + 0 >= 40) ? 1 : 0 }')" \
    "max |s33 - mean| / |mean| = $homog over $nh rows (at least 40)"
fi
if [ -s "$WORK/element.table" ] && [ -s "$WORK/cube.table" ]; then
  read -r same ns <<<"$(awk 'FNR == NR { s[$1] = $3; next } ($1 in s) { n++; r = ($3 - s[$1]) / $3; if (r < 0) r = -r; if (r > m) m = r } END { printf "%.4e %d", m, n }' \
    "$WORK/element.table" "$WORK/cube.table")"
  check "cube equals one element" "$(awk -v d="$same" -v n="$ns" 'BEGIN { print (d + 0 <= 1e-5 && n + 0 >= 40) ? 1 : 0 }')" \
    "max relative difference $same over $ns common times (at least 40)"
fi

# --- 6. Stock ccx, built-in *ELASTIC, against the library with damage off --------------------
LINEAR=(damage_model=0 eos_model=0 heating=0)
ELASTIC="$("$WORK/tr_ccx_props" elastic basalt "${LINEAR[@]}")"
CARDS_LIN="$("$WORK/tr_ccx_props" material "$MAT" basalt "${LINEAR[@]}")"
ESMALL=1e-4
deck 1 "$(printf '*MATERIAL, NAME=STOCK\n*ELASTIC\n%s' "$ELASTIC")" STOCK "$ESMALL" 1e-4 1e-4 1e-4 1 >"$WORK/stock.inp"
deck 1 "$CARDS_LIN" "$MAT" "$ESMALL" 1e-4 1e-4 1e-4 1 >"$WORK/library.inp"
DSLOT=1
if run "$STOCK_CCX" stock && run "$EXT_CCX" library; then
  table stock
  table library
  res="$(paste "$WORK/stock.table" "$WORK/library.table" | awk '
    { n++; r = ($3 - $11) / $3; if (r < 0) r = -r; if (r > m) m = r
      u = ($8 - $16) / $8; if (u < 0) u = -u; if (u > mu) mu = u
      l = ($13 > $14 ? $13 : $14) / ($11 < 0 ? -$11 : $11); if (l > ml) ml = l }
    END { printf "%.4e %.4e %.4e %.6e %.6e %d", m, mu, ml, $3, $11, n }')"
  read -r rs ru rl s_stock s_lib nrows <<<"$res"
  # one increment, printed once, in each deck: exactly one row each, at the same time
  check "stock and library: one compared row each" \
    "$(awk -v n="$nrows" -v a="$(wc -l <"$WORK/stock.table")" -v b="$(wc -l <"$WORK/library.table")" 'BEGIN { print (n == 1 && a == 1 && b == 1) ? 1 : 0 }')" \
    "$nrows rows compared, $(wc -l <"$WORK/stock.table") and $(wc -l <"$WORK/library.table") in the tables"
  check "stock *ELASTIC and the library give the same axial stress" "$(le "$rs" 1e-3)" \
    "stock $s_stock Pa, library $s_lib Pa, relative $rs"
  check "stock *ELASTIC and the library give the same lateral expansion" "$(le "$ru" 1e-3)" "relative $ru"
  check "library: lateral stress free in the elastic check" "$(le "$rl" 1e-6)" "relative $rl"
fi

# --- 7. The algorithmic tangent through the peak -----------------------------------------------
CARDS_T="$("$WORK/tr_ccx_props" material "$MAT" basalt tangent=1)"
DSLOT="$("$WORK/tr_ccx_props" slot damage basalt)"
PERIOD_T="$(awk -v e="$EPAST" -v r="$RATE" 'BEGIN { printf "%.10g", e / r }')"
deck 1 "$CARDS_T" "$MAT" "$EPAST" "$PERIOD_T" "$INC" "$INC" 5 >"$WORK/tangent.inp"
"$BRITTLE" point --material basalt --path uniaxial-stress --rate "$RATE" \
  --strain-increment "$INC" --max-strain "$(awk -v e="$EPAST" 'BEGIN { printf "%.10g", -log(1 - e) }')" \
  --csv "$WORK/driver.csv" >"$WORK/driver.log"
if run "$EXT_CCX" tangent; then
  table tangent
  # The peak of -s33, where it is reached, and the stress and strain at the end.
  read -r peak at_peak last_stress last_strain <<<"$(awk -v L="$L" '
    { c = -$3; e = -$2 / L; if (c > p) { p = c; ep = e }; last = c; el = e }
    END { printf "%.6e %.6e %.6e %.6e", p, ep, last, el }' "$WORK/tangent.table")"
  check "tangent = 1: ccx converges to the end of the path" \
    "$(awk -v e="$last_strain" -v m="$EPAST" 'BEGIN { print (e >= 0.999 * m) ? 1 : 0 }')" \
    "final axial strain $last_strain of $EPAST"
  check "tangent = 1: the path goes past the peak" \
    "$(awk -v p="$peak" -v l="$last_stress" -v ep="$at_peak" -v el="$last_strain" 'BEGIN { print (el > ep && l < 0.9 * p) ? 1 : 0 }')" \
    "peak $peak Pa at axial strain $at_peak, $last_stress Pa at $last_strain"
  awk -v ep="$at_peak" -v L="$L" '(-$2 / L) < ep' "$WORK/tangent.table" >"$WORK/rising.table"
  compare rising
  rows rising elastic 5
  rows rising damage 30
  check "tangent = 1: the curve up to the peak matches the driver" "$(le "$(val rising damage_rel)" 1e-4)" \
    "max relative difference $(val rising damage_rel)"
  echo "calculix: tangent = 1: peak $peak Pa at axial strain $at_peak; at the end $last_stress Pa at $last_strain"
fi

echo "calculix: $passed passed, $failed failed"
[ "$failed" = 0 ]
