"""The library's layers include one way only (DESIGN.md): a file may include its own layer and the
layers below it, never one above, and nothing includes the two clients (app/, python/).

    core  <-  reference, fast  <-  sim  <-  compare  <-  analysis  <-  app, python
"""
import os
import re
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("JAMPACK_SOURCE_DIR", Path(__file__).resolve().parents[2]))

# Layer -> the layers its files may include (its own included).
ALLOWED = {
    "core": {"core"},
    "reference": {"core", "reference"},
    "fast": {"core", "fast"},
    "sim": {"core", "reference", "fast", "sim"},
    "compare": {"core", "reference", "fast", "sim", "compare"},
    "analysis": {"core", "reference", "fast", "sim", "compare", "analysis"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/', re.MULTILINE)


def project_includes(path):
    """The top-level folders named by a file's quoted #include lines."""
    return INCLUDE.findall(path.read_text(encoding="utf-8", errors="replace"))


def sources(layer):
    return sorted(p for p in (SOURCE / layer).rglob("*") if p.suffix in {".hpp", ".cpp", ".h"})


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_a_layer_includes_only_itself_and_the_layers_below(layer):
    files = sources(layer)
    assert files, f"{layer}/ holds no sources: the layer table is out of date"
    upward = [(p.relative_to(SOURCE).as_posix(), top) for p in files for top in project_includes(p)
              if top in ALLOWED or top in {"app", "python"}
              if top not in ALLOWED[layer]]
    assert not upward, f"includes upward (file, layer included): {upward}"


def test_the_scan_sees_an_upward_include(tmp_path):
    # The pattern the test relies on, on a line written as the sources write them.
    f = tmp_path / "x.cpp"
    f.write_text('#include <vector>\n#include "sim/run.hpp"\n  # include "app/commands.hpp"\n')
    assert project_includes(f) == ["sim", "app"]
