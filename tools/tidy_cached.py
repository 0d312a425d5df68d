#!/usr/bin/env python3
"""clang-tidy over translation units, skipping those already found clean with the same input.

clang-tidy costs three to four times a compile per unit and, unlike the compiler, has no cache, so
tools/lint.sh re-checked every unit on every run. A unit's result depends only on what clang-tidy
reads: the unit and every header it includes (with their comments, because NOLINT lives in
comments), its compile flags, the .clang-tidy file, and the clang-tidy binary. This script hashes
exactly that and records the key of every unit that came out clean. The headers are the ones the
build's own dependency file (OBJECT.d, written by the compiler, also on a ccache hit) lists; a unit
without one is preprocessed instead (-E -C), which costs about a second. A unit whose key is recorded is
not checked again; any change to the unit, a header, a flag, the checks or the tool gives a new key.
Only clean results are recorded, so a finding is reported again on every run until it is fixed.

Paths inside this clone are written relative to it before hashing, so a fresh clone in another
folder hits the entries of an earlier one (as ccache does with CCACHE_BASEDIR).

  tools/tidy_cached.py BUILD_DIR UNIT... [-j N]

The cache is $FIELDTRACK_TIDY_CACHE, else $XDG_CACHE_HOME/fieldtrack-tidy, else
~/.cache/fieldtrack-tidy. Exit status: 0 when every unit is clean, 1 otherwise.
"""

import argparse
import concurrent.futures
import functools
import hashlib
import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def cache_dir() -> Path:
    if os.environ.get("FIELDTRACK_TIDY_CACHE"):
        return Path(os.environ["FIELDTRACK_TIDY_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "fieldtrack-tidy"


def compile_commands(build: Path) -> dict:
    entries = json.loads((build / "compile_commands.json").read_text())
    commands = {}
    for e in entries:
        args = e["arguments"] if "arguments" in e else shlex.split(e["command"])
        commands[str((Path(e["directory"]) / e["file"]).resolve())] = (e["directory"], args)
    return commands


def preprocess_args(args: list) -> list:
    """The unit's compile command, turned into one that writes the preprocessed unit to stdout."""
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
            continue
        if a in ("-o", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if a in ("-c", "-MD", "-MMD") or a.startswith("-o"):
            continue
        out.append(a)
    return out + ["-E", "-C", "-P"]


def relative_to_root(text: bytes) -> bytes:
    return text.replace(str(ROOT).encode(), b"<root>")


_file_hashes: dict = {}


def file_hash(path: Path) -> bytes:
    key = str(path)
    if key not in _file_hashes:
        _file_hashes[key] = hashlib.sha256(path.read_bytes()).digest()
    return _file_hashes[key]


def included_files(unit: str, directory: str, args: list):
    """The files the compiler read for this unit, from the dependency file next to its object; None
    when there is none, or it is older than the unit."""
    if "-o" not in args:
        return None
    depfile = Path(directory) / (args[args.index("-o") + 1] + ".d")
    try:
        if depfile.stat().st_mtime < Path(unit).stat().st_mtime:
            return None
        text = depfile.read_text()
    except OSError:
        return None
    _, _, deps = text.partition(": ")
    files = [resolved(directory, d) for d in deps.replace("\\\n", " ").split()]
    return files or None


@functools.lru_cache(maxsize=None)
def resolved(directory: str, path: str) -> Path:
    return (Path(directory) / path).resolve()


def key_of(unit: str, directory: str, args: list, fixed: bytes) -> str:
    h = hashlib.sha256(fixed)
    h.update(relative_to_root("\0".join(args).encode()))
    h.update(b"\0" + relative_to_root(unit.encode()) + b"\0")
    files = included_files(unit, directory, args)
    try:
        if files is not None:
            for f in files:
                h.update(relative_to_root(str(f).encode()) + b"\0" + file_hash(f))
            return h.hexdigest()
    except OSError:
        pass  # a listed header is gone: preprocess instead
    pre = subprocess.run(preprocess_args(args), cwd=directory, stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, check=False)
    if pre.returncode != 0:
        return ""  # cannot key it: check it every time
    h.update(b"preprocessed\0" + relative_to_root(pre.stdout))
    return h.hexdigest()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build")
    parser.add_argument("units", nargs="+")
    parser.add_argument("-j", type=int, default=2)
    opts = parser.parse_args()
    build = Path(opts.build).resolve()
    commands = compile_commands(build)
    version = subprocess.run(["clang-tidy", "--version"], stdout=subprocess.PIPE, check=True).stdout
    fixed = version + b"\0" + (ROOT / ".clang-tidy").read_bytes() + b"\0"
    store = cache_dir()
    store.mkdir(parents=True, exist_ok=True)

    def check(unit: str):
        path = str((ROOT / unit).resolve())
        if path not in commands:
            return unit, False, f"{unit}: not in {build}/compile_commands.json\n", False
        directory, args = commands[path]
        key = key_of(path, directory, args, fixed)
        if key and (store / key).exists():
            return unit, True, "", True
        run = subprocess.run(["clang-tidy", "-p", str(build), "--quiet", path], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, check=False)
        clean = run.returncode == 0
        if clean and key:
            tmp = store / f".{key}.{os.getpid()}"
            tmp.write_text(unit + "\n")
            tmp.replace(store / key)
        return unit, clean, run.stdout.decode(errors="replace"), False

    failed, reused = [], 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, opts.j)) as pool:
        for unit, clean, output, cached in pool.map(check, opts.units):
            reused += cached
            if output:
                sys.stdout.write(output)
            if not clean:
                failed.append(unit)
    print(f"clang-tidy: {len(opts.units) - reused} units checked, {reused} unchanged since found clean "
          f"(cache {store})")
    for unit in failed:
        print(f"clang-tidy: findings in {unit}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
