"""The repository stands on its own: no code, doc or script refers to a file outside it
(the papers are cited as papers), and no committed file names an absolute path of the
machine it was written on."""

import os
import re
import subprocess

from conftest import ROOT

# Paths that lead out of a clone: the team's notes and seed files, or a machine's tree.
OUTSIDE = re.compile(r"design\.md|architecture\.md|\bshared/|\bseeds?/0|\.\./\.\./\.\.|(^|[\s\"'(=])/(work|root|home)/")


def tracked_text_files():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    for name in out.splitlines():
        path = os.path.join(ROOT, name)
        if name.endswith((".png", ".lock", ".parquet")) or not os.path.isfile(path):
            continue
        try:
            with open(path, encoding="utf-8") as f:
                yield name, f.read()
        except UnicodeDecodeError:
            continue


def test_no_file_refers_outside_the_repository():
    hits = []
    for name, text in tracked_text_files():
        for i, line in enumerate(text.splitlines(), 1):
            if OUTSIDE.search(line):
                hits.append(f"{name}:{i}: {line.strip()[:120]}")
    assert hits == [], "\n".join(hits)


def test_the_pattern_finds_what_it_must():
    # The examples are assembled from parts so that this file itself holds no such path.
    notes, team, seed, up = "design" + ".md", "shared" + "/", "seeds" + "/0", "../" * 3
    for bad in [f"see {notes} §3", f"../{team}{seed}00_x.txt", f"{seed}01 Table 4", "/" + "work/main/x", up + "x"]:
        assert OUTSIDE.search(bad), bad
    for good in [
        "../../resources/parameters.json",
        "Chen et al., Drones 2024, 8, 533",
        "fmus/separation",
        "fuzz/work/<target>",
    ]:
        assert not OUTSIDE.search(good), good
