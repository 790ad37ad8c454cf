#!/bin/sh
# doc_block.sh FILE INFO [AFTER]: prints the first fenced code block of the markdown FILE whose
# opening fence is ```INFO (INFO empty: a bare ``` fence), searching from the first line that
# contains AFTER when given. Exit 1 when there is none. The package test builds and checks
# docs/cpp.md's blocks with it, so the page stays what a run backs.
awk -v info="$2" -v after="$3" '
  after != "" && !seen { if (index($0, after)) seen = 1; next }
  /^```/ {
    if (open) { if (want) { found = 1; exit } open = 0; next }
    open = 1; want = (substr($0, 4) == info); next
  }
  open && want { print }
  END { exit !found }' "$1"
