#!/usr/bin/env python3
"""The layering law of ARCHITECTURE.md, checked against the code.

ARCHITECTURE.md's module table lists the modules lowest first, each with the project modules it
depends on in its last column. This check reads every `#include "MODULE/..."` of every source file
of each module and fails when
  - a module includes a module listed below it (data flows one way), or
  - the table's "depends on" column is not exactly the set of project modules the code includes
    (so the column stays true as the code grows).
Usage: check_layers.py REPOSITORY_ROOT
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
text = (root / "ARCHITECTURE.md").read_text()
table = text.split("## Modules (lowest first)", 1)[1].split("\n## ", 1)[0]

order, stated = [], {}
for line in table.splitlines():
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if len(cells) < 3 or not re.fullmatch(r"`[a-z_]+/`", cells[0]):
        continue
    module = cells[0].strip("`/")
    order.append(module)
    stated[module] = set(re.findall(r"`([a-z_]+)/`", cells[-1]))

if len(order) < 5:
    sys.exit(f"ARCHITECTURE.md: the module table has {len(order)} rows; expected the modules")

include = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/', re.M)
failures = []
for position, module in enumerate(order):
    folder = root / module
    if not folder.is_dir():
        failures.append(f"{module}/: listed in ARCHITECTURE.md but not a folder")
        continue
    used = {}
    for f in sorted(folder.rglob("*")):
        if f.suffix not in (".cpp", ".hpp", ".h", ".cc") or not f.is_file():
            continue
        for dep in include.findall(f.read_text(errors="replace")):
            if dep != module and (root / dep).is_dir():
                used.setdefault(dep, f.relative_to(root))
    for dep, where in sorted(used.items()):
        if dep not in order:
            failures.append(f"{where} includes {dep}/, which the module table does not list")
        elif order.index(dep) > position:
            failures.append(f"{where} includes {dep}/, listed below {module}/ (a climb back up)")
    if set(used) != stated[module]:
        failures.append(f"{module}/: 'depends on' says {sorted(stated[module])}, "
                        f"the code includes {sorted(used)}")

# Every folder of library or module sources is in the table (tests/ and bench/ consume them all).
consumers = {"tests", "bench", "examples", "scripts", "docs", "cmake", "scenes"}
for d in sorted(root.iterdir()):
    if (d.is_dir() and not d.name.startswith((".", "build")) and d.name not in consumers
            and d.name not in order and any(d.rglob("*.cpp"))):
        failures.append(f"{d.name}/: holds sources but is not in ARCHITECTURE.md's module table")

for f in failures:
    print("layering:", f)
print(f"{len(order)} modules checked, {len(failures)} violations")
sys.exit(1 if failures else 0)
