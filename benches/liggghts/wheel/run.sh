#!/usr/bin/env bash
# Wheel cross-check: our engine against LIGGGHTS 3.8.0, the same bed and the
# same wheel motion (README.md, "Wheel cross-check against LIGGGHTS").
#
#   benches/liggghts/wheel/run.sh        # 5 placements x 2 sinkages x 2 codes: ~30 min on 2 busy cores
#   PLACEMENTS="0.28" SINKAGES="0.03" benches/liggghts/wheel/run.sh   # one pair, ~2.5 min
#   WORK=dir (default target/liggghts-wheel): bed, series and tables stay there;
#   a bed.dump already in WORK is reused (FRESH=1 settles a new one).
#   Protocol checks (README): TEND=0.4 stops at the end of the hold; TAG=name
#   suffixes the files; LIG_VARS="-var mu_pw 0 ..." and OURS_ARGS="--mu-pg 0 ..."
#   change the particle-wall coefficients on both sides.
#
# 1. in.bed settles 7,539 two-sphere clumps in a 0.8 x 0.48 m box (LIGGGHTS,
#    deterministic: fixed seeds, one rank);
# 2. examples/liggghts_wheel.rs reads the sphere dump, measures the mean
#    surface, and prints the heights of each run;
# 3. for each wheel start x (PLACEMENTS: another realisation of the contact
#    network under the wheel) and sinkage: in.wheel (LIGGGHTS, from the
#    restart) and our example (from the dump), one after the other;
# 4. compare.py writes WORK/table$TAG.md and .csv: each run, and each sinkage
#    pooled over the placements.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../../.." && pwd)"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
WORK="${WORK:-$CARGO_TARGET_DIR/liggghts-wheel}"
SINKAGES="${SINKAGES:-0.03 0.045}"
PLACEMENTS="${PLACEMENTS:-0.28 0.2825 0.285 0.2875 0.29}"
RIM=0.3; SLIP=0.216; SETTLE=0.4; TEND="${TEND:-1.2}"; TAG="${TAG:-}"
read -r -a LIGV <<< "${LIG_VARS:-}"; read -r -a OURA <<< "${OURS_ARGS:-}"
command -v liggghts >/dev/null || { echo "liggghts not found (apt-get install -y liggghts)" >&2; exit 1; }
mkdir -p "$WORK"
cp "$HERE"/in.bed "$HERE"/in.wheel "$HERE"/mkwheel.py "$WORK"/
(cd "$ROOT" && cargo build --release --example liggghts_wheel >&2)
OURS="$CARGO_TARGET_DIR/release/examples/liggghts_wheel"
cd "$WORK"
python3 mkwheel.py 0.5349 0.1699 72 wheel.stl
if [ ! -f bed.dump ] || [ "${FRESH:-0}" = 1 ]; then
  echo "== LIGGGHTS: fill and settle" >&2
  liggghts -in in.bed -var fillz 0.34 -var settle 10000 -log log.bed > out.bed 2>&1
fi
"$OURS" --dump bed.dump surface | tee surface.txt
VX="$(python3 -c "print($RIM*(1-$SLIP))")"
PERIOD="$(python3 -c "import math; print(2*math.pi*0.5349/2/$RIM)")"
args=(); ndowns=(); wzs=""
for x0 in $PLACEMENTS; do
  for d in $SINKAGES; do
    line="$(grep "^PLAN sinkage=$d " surface.txt)" || { echo "no plan for sinkage $d (the example prints 0.03 and 0.045)" >&2; exit 1; }
    val() { echo "$line" | sed -n "s/.* $1=\([^ ]*\).*/\1/p"; }
    wz="$(val wz)"; wzs="$(val wzs)"; nd="$(val ndown)"
    nhold=$(python3 -c "print(round($SETTLE/1e-4) - $nd)")
    ntravel=$(python3 -c "print(round(($TEND-$SETTLE)/1e-4))")
    mm=$(python3 -c "print(round($d*1000))")
    f="${mm}_x${x0}$TAG"
    echo "== LIGGGHTS, sinkage $d m, x0 $x0 m (wz $wz, $nd steps down)" >&2
    /usr/bin/time -f "%e s wall" liggghts -in in.wheel -var x0 "$x0" -var wzs "$wzs" -var wz "$wz" -var ndown "$nd" -var nhold "$nhold" \
      -var ntravel "$ntravel" -var vx "$VX" -var period "$PERIOD" -var out "lig_$f.txt" "${LIGV[@]}" -log none > "out.lig_$f" 2>&1
    tail -1 "out.lig_$f" >&2
    echo "== ours, sinkage $d m, x0 $x0 m" >&2
    /usr/bin/time -f "%e s wall" "$OURS" --dump bed.dump "${OURA[@]}" run --sinkage "$d" --rim $RIM --slip $SLIP --settle $SETTLE \
      --t-end "$TEND" --x0 "$x0" --out "ours_$f.csv" 2> "out.ours_$f"
    grep "^BED" "out.ours_$f" >&2 || true
    tail -1 "out.ours_$f" >&2
    args+=("${mm}mm@$x0" "ours_$f.csv" "lig_$f.txt"); ndowns+=("$nd")
  done
done
python3 "$HERE/compare.py" --window 0.7 1.2 --hold 0.36 0.4 --plunge 0.15 0.24 --x0 0.28 --vx "$VX" --settle $SETTLE --wzs-lig "$wzs" \
  --ndown "${ndowns[@]}" --out "table$TAG" "${args[@]}"
echo "wrote $WORK/table$TAG.md and $WORK/table$TAG.csv" >&2
