#!/usr/bin/env bash
# Fill-and-settle benchmark: LIGGGHTS 3.8.0 (peer scene) vs our engine, same
# invocation, 1 and 2 threads/ranks.
#
#   benches/liggghts/run.sh [STEPS]          # default 12000 (the peer's settle)
#   CLUMPS=1 benches/liggghts/run.sh 3000    # also the 2-sphere clump scene
#   ONLY=clumps benches/liggghts/run.sh 3000 # just the clump scene
#   REPS=3 (default 3)                       # alternating runs per row; medians
#   PEER_DIR=path/to/peers/liggghts          # default: ../shared/peers/liggghts
#
# Installs liggghts with apt-get when it is missing. Prints a table:
# ms/step, us per particle(sphere)-step, and the throughput ratio ours/LIGGGHTS,
# each the median over REPS runs that alternate LIGGGHTS and ours, so that
# both sides see the same machine load. The same rows, with every run, go to
# $CARGO_TARGET_DIR/bench/liggghts.json (default target/bench/liggghts.json):
# {"steps", "reps", "dt_s", "rows": [{"scene", "threads", "steps", "reps",
# "ours_spheres", "ours_ms_per_step", "ours_us_per_sphere_step",
# "liggghts_spheres", "liggghts_ms_per_step", "liggghts_us_per_sphere_step",
# "ratio", "ours_runs_us", "liggghts_runs_us"}]}; null where LIGGGHTS did not
# run (2 ranks without mpirun).
set -euo pipefail
STEPS="${1:-12000}"
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
PEER_DIR="${PEER_DIR:-$ROOT/../shared/peers/liggghts}"
if ! command -v liggghts >/dev/null 2>&1; then
  echo "installing liggghts ..." >&2
  (apt-get install -y liggghts || (apt-get update && apt-get install -y liggghts)) >&2
fi
[ -f "$PEER_DIR/in.fill" ] || { echo "peer inputs not found in $PEER_DIR (set PEER_DIR)" >&2; exit 1; }
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
cp "$PEER_DIR"/in.* "$WORK"/

MPI=""
if command -v mpirun >/dev/null 2>&1; then
  MPI="mpirun"
  MPIFLAGS="-np 2"
  if [ "$(id -u)" = 0 ]; then MPIFLAGS="--allow-run-as-root --oversubscribe $MPIFLAGS"; fi
fi

# "Loop time of T on P procs for S steps with A atoms" -> "T A"
lig() { # input, ranks
  local input="$1" ranks="$2" log="$WORK/log.$1.$2"
  if [ "$ranks" = 1 ]; then
    (cd "$WORK" && liggghts -in "$input" -var fillz 0.34 -var settle "$STEPS" -log none > "$log" 2>&1)
  else
    (cd "$WORK" && $MPI $MPIFLAGS liggghts -in "$input" -var fillz 0.34 -var settle "$STEPS" -log none > "$log" 2>&1)
  fi
  awk '/^Loop time of/ {print $4, $12}' "$log" | tail -1
}

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
(cd "$ROOT" && cargo build --release --example dem_bench >&2)
BENCH="$CARGO_TARGET_DIR/release/examples/dem_bench"
ours() { # threads, extra args
  local t="$1"; shift
  RAYON_NUM_THREADS="$t" "$BENCH" --steps "$STEPS" "$@" | tee -a "$WORK/ours.log" >&2
  grep '^RESULT' "$WORK/ours.log" | tail -1
}
field() { sed -n "s/.*$1=\([^ ]*\).*/\1/p"; }

median() { sort -g | awk '{a[NR]=$1} END{ if (NR) print a[int((NR+1)/2)] }'; }
REPS="${REPS:-3}"
rows=()
json_rows=()
# A number, or null for the table's "-".
jnum() { if [ "$1" = "-" ] || [ -z "$1" ]; then echo null; else echo "$1"; fi; }
jlist() { local IFS=,; echo "[$*]"; }
scenes=()
[ "${ONLY:-spheres}" = spheres ] && scenes+=("spheres in.fill")
{ [ "${CLUMPS:-0}" = 1 ] || [ "${ONLY:-}" = clumps ]; } && scenes+=("clumps in.fill_clump")
for sc in "${scenes[@]}"; do
  set -- $sc; kind="$1"; input="$2"
  extra=(); [ "$kind" = clumps ] && extra=(--clumps)
  for t in 1 2; do
    o_ms_all=(); o_us_all=(); l_ms_all=(); l_us_all=(); l_n=""
    for rep in $(seq "$REPS"); do
      echo "== $kind, $t thread(s)/rank(s), run $rep of $REPS" >&2
      if [ "$t" = 2 ] && [ -z "$MPI" ]; then lig_out=""; else lig_out="$(lig "$input" "$t")"; fi
      if [ -n "$lig_out" ]; then
        read -r l_t l_n <<<"$lig_out"
        # LIGGGHTS counts spheres as atoms also for multisphere clumps.
        l_ms_all+=("$(awk -v t="$l_t" -v s="$STEPS" 'BEGIN{printf "%.3f", 1e3*t/s}')")
        l_us_all+=("$(awk -v t="$l_t" -v s="$STEPS" -v n="$l_n" 'BEGIN{printf "%.4f", 1e6*t/(s*n)}')")
        echo "   LIGGGHTS: ${l_ms_all[-1]} ms/step, ${l_us_all[-1]} us/sphere-step" >&2
      fi
      our_out="$(ours "$t" "${extra[@]}")"
      o_ms_all+=("$(echo "$our_out" | field ms_per_step)"); o_us_all+=("$(echo "$our_out" | field us_per_particle_step)")
      o_n="$(echo "$our_out" | field spheres)"
    done
    o_ms="$(printf '%s\n' "${o_ms_all[@]}" | median)"; o_us="$(printf '%s\n' "${o_us_all[@]}" | median)"
    if [ "${#l_us_all[@]}" -gt 0 ]; then
      l_ms="$(printf '%s\n' "${l_ms_all[@]}" | median)"; l_us="$(printf '%s\n' "${l_us_all[@]}" | median)"
      ratio="$(awk -v a="$l_us" -v b="$o_us" 'BEGIN{printf "%.2f", a/b}')"
      spread="ours ${o_us_all[*]} / LIGGGHTS ${l_us_all[*]}"
    else l_ms="-"; l_us="-"; l_n="-"; ratio="-"; spread="ours ${o_us_all[*]}"; fi
    rows+=("$(printf '%-8s %2s | %7s %9.3f %8.4f | %7s %9s %8s | %6s | %s' "$kind" "$t" "$o_n" "$o_ms" "$o_us" "$l_n" "$l_ms" "$l_us" "$ratio" "$spread")")
    json_rows+=("$(printf '{"scene": "%s", "threads": %s, "steps": %s, "reps": %s, "ours_spheres": %s, "ours_ms_per_step": %s, "ours_us_per_sphere_step": %s, "liggghts_spheres": %s, "liggghts_ms_per_step": %s, "liggghts_us_per_sphere_step": %s, "ratio": %s, "ours_runs_us": %s, "liggghts_runs_us": %s}' \
      "$kind" "$t" "$STEPS" "$REPS" "$o_n" "$o_ms" "$o_us" "$(jnum "$l_n")" "$(jnum "$l_ms")" "$(jnum "$l_us")" "$(jnum "$ratio")" \
      "$(jlist "${o_us_all[@]}")" "$(jlist "${l_us_all[@]}")")")
  done
done
echo
echo "fill-and-settle, $STEPS steps, dt 1e-4 s, medians of $REPS alternating runs (ratio = LIGGGHTS us per sphere-step / ours)"
printf '%-8s %2s | %7s %9s %8s | %7s %9s %8s | %6s | %s\n' scene thr "ours N" "ms/step" "us/p-st" "LIG N" "ms/step" "us/p-st" ratio "all runs, us/sphere-step"
for r in "${rows[@]}"; do echo "$r"; done
JSON="$CARGO_TARGET_DIR/bench/liggghts.json"
mkdir -p "$(dirname "$JSON")"
{ printf '{"bench": "liggghts_fill_settle", "steps": %s, "reps": %s, "dt_s": 1e-4, "rows": [' "$STEPS" "$REPS"
  sep=""; for r in "${json_rows[@]}"; do printf '%s%s' "$sep" "$r"; sep=", "; done
  printf ']}\n'; } > "$JSON"
echo "wrote $JSON" >&2
