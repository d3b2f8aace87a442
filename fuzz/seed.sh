#!/bin/sh
# Seeds the fuzz corpora from the public data in ../shared/data (never committed): copies
# into target/fuzz-corpus/<target>/ at the workspace root. Storage files are cut to their
# first 200 lines; two-file inputs are the XML/TOML file, the separator of src/lib.rs, then
# the data file it names.
set -eu
cd "$(dirname "$0")/.."
DATA=../shared/data
OUT=target/fuzz-corpus
[ -d "$DATA" ] || { echo "skipped: $DATA is absent"; exit 0; }
mkdir -p "$OUT/osim" "$OUT/storage" "$OUT/external_loads" "$OUT/model_toml" "$OUT/actuators" "$OUT/c3d" "$OUT/trc" \
  "$OUT/setups" "$OUT/marker_set" "$OUT/csv_table"
SEP='
%%%% data file %%%%'
n=0
# models as they are (up to 200 kB) and smaller copies keeping the structure of every model
find "$DATA" -name '*.osim' | sort | while read -r f; do
  n=$((n + 1))
  if [ "$(wc -c < "$f")" -le 200000 ]; then cp "$f" "$OUT/osim/seed_$n.osim"; fi
  python3 fuzz/shrink_osim.py "$f" "$OUT/osim/small_$n.osim" 3 || true
done
find "$DATA" \( -name '*.sto' -o -name '*.mot' \) | sort | while read -r f; do
  n=$((n + 1)); head -n 200 "$f" > "$OUT/storage/seed_$n.sto"
done
for f in models/*.mot; do
  n=$((n + 1)); head -n 200 "$f" > "$OUT/storage/demo_$n.mot"
done
# ExternalLoads files and their datafile
grep -l '<ExternalLoads' -r "$DATA" --include='*.xml' | sort | while read -r f; do
  n=$((n + 1))
  d=$(sed -n 's:.*<datafile>[[:space:]]*\([^<]*[^<[:space:]]\)[[:space:]]*</datafile>.*:\1:p' "$f" | head -n 1)
  dir=$(dirname "$f")
  { cat "$f"; printf '%s\n' "$SEP"; if [ -n "$d" ] && [ -f "$dir/$d" ]; then head -n 200 "$dir/$d"; fi; } \
    > "$OUT/external_loads/seed_$n.xml"
done
# actuator files
grep -l '<ForceSet' -r "$DATA" --include='*.xml' | sort | while read -r f; do
  n=$((n + 1)); cp "$f" "$OUT/actuators/seed_$n.xml"
done
# TOML models: the repository's, and the .osim models the converter writes
for f in models/lower_limb_*.toml; do
  s=$(basename "$f" .toml); s=${s#lower_limb_}
  { cat "$f"; printf '%s\n' "$SEP"; head -n 200 "models/demo_grf_$s.mot"; } > "$OUT/model_toml/$s.toml"
done
for f in models/muscles_*.toml crates/myoforce-io/tests/models/*.toml; do
  cp "$f" "$OUT/model_toml/$(basename "$f")"
done
if [ -x target/release/myoforce ]; then
  find "$DATA" -name '*.osim' | sort | while read -r f; do
    n=$((n + 1))
    target/release/myoforce convert --model "$f" --out "$OUT/model_toml/converted_$n.toml" >/dev/null 2>&1 || true
  done
fi
# marker files: TRC cut to 40 lines (the NumFrames of the header no longer agrees: an error
# path; the TRC of two frames keeps a valid file), C3D files shortened to 8 frames by ezc3d
find "$DATA" -name '*.trc' | sort | while read -r f; do
  n=$((n + 1)); head -n 40 "$f" > "$OUT/trc/cut_$n.trc"
  n=$((n + 1)); head -n 8 "$f" | sed '3s/^\([^\t]*\t[^\t]*\t\)[^\t]*/\1     2/' > "$OUT/trc/seed_$n.trc"
done
find "$DATA" -name '*.c3d' | sort | while read -r f; do
  n=$((n + 1)); python3 fuzz/shrink_c3d.py "$f" "$OUT/c3d/seed_$n.c3d" 8 || true
  n=$((n + 1)); python3 fuzz/shrink_c3d.py "$f" "$OUT/c3d/one_$n.c3d" 1 || true
done
# OpenSim tool setups (and IKTaskSet files), marker sets: the data's and the repository's
grep -lE '<(AnalyzeTool|InverseDynamicsTool|InverseKinematicsTool|ScaleTool|IKTaskSet)' -r "$DATA" models \
  --include='*.xml' | sort | while read -r f; do
  n=$((n + 1)); cp "$f" "$OUT/setups/seed_$n.xml"
done
grep -l '<MarkerSet' -r "$DATA" models --include='*.xml' | sort | while read -r f; do
  n=$((n + 1)); cp "$f" "$OUT/marker_set/seed_$n.xml"
done
# CSV tables (knee forces, EMG) cut to 200 lines, and with bare \r line ends
find "$DATA" -name '*.csv' | sort | while read -r f; do
  n=$((n + 1)); head -n 200 "$f" > "$OUT/csv_table/seed_$n.csv"
  n=$((n + 1)); head -n 40 "$f" | tr '\n' '\r' > "$OUT/csv_table/cr_$n.csv"
done
for t in osim storage external_loads model_toml actuators c3d trc setups marker_set csv_table; do
  echo "$t: $(ls "$OUT/$t" | wc -l) files, $(du -sh "$OUT/$t" | cut -f1)"
done
