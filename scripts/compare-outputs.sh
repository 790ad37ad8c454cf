#!/usr/bin/env bash
# Compares the outputs of two roughgas executables on the demo scene and on a small sweep:
# summary.json / sweep.json and every CSV must be identical apart from `cost`, the version
# strings, the `schema_version` key, cpu_s columns (and the intended text changes listed in normalise()).
#   scripts/compare-outputs.sh OLD_EXE NEW_EXE [WORKDIR]
# An OLD_EXE of another revision: git worktree add /tmp/old REV && cmake -S /tmp/old -B
# /tmp/old/build -G Ninja -DROUGHGAS_TESTS=OFF -DROUGHGAS_BENCH=OFF && cmake --build
# /tmp/old/build --target roughgas.
set -euo pipefail
cd "$(dirname "$0")/.."
old=$1 new=$2 work=${3:-$(mktemp -d)}
for side in old new; do
  exe=${!side}
  "$exe" run scenes/demo.toml --out "$work/$side/demo" --quiet
  "$exe" sweep scenes/demo.toml --out "$work/$side/sweep" --quiet --set run.replicas=4 \
    --set run.sample=200 --vary collision.r=0.1,0.5
done
python3 - "$work" <<'PY'
import json, pathlib, re, sys
work = pathlib.Path(sys.argv[1])

def normalise(j):
    """Drops what may differ: cost, versions, schema_version; and the intended text changes of
    the redesign: method texts cite docs/statistics.md (not a file outside the repository), and
    the steady-state detail rounds its value(error) texts by the one PDG formatter."""
    if isinstance(j, dict):
        out = {k: normalise(v) for k, v in j.items()
               if k not in ("cost", "version", "schema_version")}
        if isinstance(out.get("detail"), str):
            out["detail"] = re.sub(r"-?[0-9.]+\([0-9.]+\)", "V(E)", out["detail"])
        return out
    if isinstance(j, list):
        return [normalise(v) for v in j]
    if isinstance(j, str):
        return j.replace("(see docs/statistics.md)", "(see statistics.md)")
    return j

def csv_text(p):
    """The CSV with the version in its header masked and cpu_s columns (cost) dropped."""
    lines = re.sub(r"^# roughgas \S+", "# roughgas VERSION", p.read_text(), flags=re.M).splitlines()
    header = next((l.split(",") for l in lines if l and not l.startswith("#")), [])
    drop = {i for i, name in enumerate(header) if name == "cpu_s"}
    return [l if l.startswith("#") else ",".join(c for i, c in enumerate(l.split(",")) if i not in drop)
            for l in lines]

bad = 0
compared = 0
for new in sorted((work / "new").rglob("*")):
    rel = new.relative_to(work / "new")
    old = work / "old" / rel
    if new.suffix not in (".json", ".csv") or new.name == "manifest.json":
        continue
    compared += 1
    if not old.exists():
        print(f"only in new: {rel}"); bad += 1; continue
    same = (normalise(json.loads(old.read_text())) == normalise(json.loads(new.read_text()))
            if new.suffix == ".json" else csv_text(old) == csv_text(new))
    if not same:
        print(f"differs: {rel}"); bad += 1
for old in sorted((work / "old").rglob("*")):
    rel = old.relative_to(work / "old")
    if old.suffix in (".json", ".csv") and not (work / "new" / rel).exists():
        print(f"only in old: {rel}"); bad += 1
print(f"{compared} files compared, {bad} differ")
sys.exit(1 if bad else 0)
PY
