#!/usr/bin/env bash
# Regenerates docs/images/architecture.dot from the dependency rules (cmake/DssDependencyRules.cmake) and, where
# Graphviz is installed (Debian package graphviz), docs/images/architecture.png from it. The ctest
# architecture_picture_current fails when the committed .dot no longer matches the rules.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cmake -DDOT="$root/docs/images/architecture.dot" -P "$root/cmake/DssDependencyRules.cmake"
if command -v dot >/dev/null; then
  dot -Tpng -Gdpi=80 "$root/docs/images/architecture.dot" -o "$root/docs/images/architecture.png"
else
  echo "architecture_graph: Graphviz's dot is not installed (apt-get install graphviz); only the .dot was written" >&2
fi
