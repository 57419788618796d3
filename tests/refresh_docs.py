#!/usr/bin/env python3
"""Rewrite the outputs of the examples in README.md, docs/paper-reproduction.md, docs/comfort.md.

Developer tool (tests/test_docs.c checks the same examples in `make test`, without
Python).  In every ``` block, each line "$ COMMAND" is run with sh in one scratch
directory (build/bin on PATH, a copy of spectra/), and the lines after it, up to the
next "$ " line or the end of the block, are replaced by what it printed.
    /usr/bin/python3 tests/refresh_docs.py
"""
import os, shutil, subprocess, tempfile

DOCS = ["README.md", "docs/paper-reproduction.md", "docs/comfort.md", "docs/comfort-maps.md", "docs/spectra.md",
        "spectra/README.md", "docs/models.md"]

def main():
    top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    scratch = tempfile.mkdtemp(prefix="skytrain-docs-")
    shutil.copytree(os.path.join(top, "spectra"), os.path.join(scratch, "spectra"))
    shutil.copytree(os.path.join(top, "models"), os.path.join(scratch, "models"))
    env = dict(os.environ, PATH=os.path.join(top, "build", "bin") + ":" + os.environ["PATH"])
    for doc in DOCS:
        path = os.path.join(top, doc)
        lines = open(path).read().split("\n")
        out, in_block, skipping = [], False, False
        for line in lines:
            if line.startswith("```"):
                in_block, skipping = not in_block, False
                out.append(line)
                continue
            if in_block and line.startswith("$ "):
                cmd = line[2:].split("  #")[0].rstrip()
                r = subprocess.run(["sh", "-c", cmd], cwd=scratch, env=env, stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True)   # merged, as test_docs.c reads them
                out.append(line)
                printed = r.stdout.rstrip("\n")
                if printed:
                    out.extend(printed.split("\n"))
                skipping = True
                continue
            if skipping:
                continue
            out.append(line)
        open(path, "w").write("\n".join(out))
    shutil.rmtree(scratch)

if __name__ == "__main__":
    main()
