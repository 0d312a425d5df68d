#!/usr/bin/env python3
"""Power-cut simulation of fieldtrackd's calibration store (docs/soak.md).

For each of COUNT commits: record the system calls of one real commit (the daemon's own
CalibrationStore code, run by fieldtrack-soak-store under strace), then rebuild in fresh temp
directories every state a power cut could leave after every prefix of those calls, and load each
one as the daemon does at start (fieldtrack-soak-store load). Every state must load the old or the
new record with no file rejected, and once the directory fsync after the rename has returned, the
new one.

The crash model (what may be on the disk after a power cut between call k and call k+1):
- directory entries (create, rename, unlink) are durable once their directory was fsynced after
  them; any subset of the later ones may or may not have reached the disk, in any order;
- a file's data is durable as of its last fsync; what was written after it may be lost, with the
  file then empty ("synced"), all there ("written"), its size kept but zeros in place of the lost
  bytes ("zeros") or half of it there ("torn").
Mutants of the recorded sequence (the file fsync dropped, the directory fsync dropped, the rename
moved before the fsync) are replayed through the same model to show that it tells a wrong order
from a right one.

Usage: tools/soak/power_cut.py [COUNT] [--build BUILD_DIR] [--keep]
Exit status 0 when every state of the real sequence loads as required, 1 otherwise, 2 usage.
"""

import argparse
import itertools
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROBLEMS = [os.path.join(ROOT, "docs", "examples", name) for name in ("two_points.json", "six_points.json")]
CALL = re.compile(r"^(\w+)\((.*)\)\s+=\s+(-?\d+|0x[0-9a-f]+)")
VARIANTS = ("synced", "written", "zeros", "torn")


def unescape(arg):
    """A strace -xx string argument ("\\x2f\\x74...") as bytes; None when it is not a string."""
    arg = arg.strip()
    if not (arg.startswith('"') and '"' in arg[1:]):
        return None
    body = arg[1:arg.rindex('"')]
    return bytes.fromhex(body.replace("\\x", ""))


def split_args(text):
    """Top-level comma-separated arguments of a strace call (strings, flags, structs)."""
    args, depth, quoted, start, i = [], 0, False, 0, 0
    while i < len(text):
        c = text[i]
        if quoted:
            if c == "\\":
                i += 1
            elif c == '"':
                quoted = False
        elif c == '"':
            quoted = True
        elif c in "{[":
            depth += 1
        elif c in "}]":
            depth -= 1
        elif c == "," and depth == 0:
            args.append(text[start:i].strip())
            start = i + 1
        i += 1
    args.append(text[start:].strip())
    return args


def record_ops(trace_file, root):
    """The mutating operations on files under root, in order, from a strace -xx log.

    Each op is a tuple: ("create", path), ("trunc", path), ("write", path, offset, data),
    ("fsync", path), ("dirsync", dir), ("rename", src, dst), ("unlink", path), ("mkdir", path).
    Paths name what the descriptor was opened as; a file written through a descriptor keeps that
    name's inode, which is what the model follows (by the inode it was created as)."""
    fds, ops = {}, []
    root = root.encode()
    for line in open(trace_file, encoding="ascii", errors="replace"):
        m = CALL.match(line)
        if not m:
            continue
        name, args, ret = m.group(1), split_args(m.group(2)), int(m.group(3), 0)
        if ret < 0:
            continue
        if name in ("openat", "open"):
            path = unescape(args[1] if name == "openat" else args[0])
            flags = args[2] if name == "openat" else args[1]
            if path is None or not path.startswith(root):
                continue
            fds[ret] = {"path": path, "offset": 0, "dir": "O_DIRECTORY" in flags}
            if "O_CREAT" in flags:
                ops.append(("create", path))
            if "O_TRUNC" in flags:
                ops.append(("trunc", path))
        elif name in ("write", "pwrite64") and int(args[0]) in fds:
            f = fds[int(args[0])]
            data = unescape(args[1])[:ret]
            offset = int(args[3]) if name == "pwrite64" else f["offset"]
            ops.append(("write", f["path"], offset, data))
            if name == "write":
                f["offset"] += ret
        elif name in ("fsync", "fdatasync") and int(args[0]) in fds:
            f = fds[int(args[0])]
            ops.append(("dirsync" if f["dir"] else "fsync", f["path"]))
        elif name == "close":
            fds.pop(int(args[0]), None)
        elif name in ("rename", "renameat", "renameat2"):
            src, dst = (args[0], args[1]) if name == "rename" else (args[1], args[3])
            src, dst = unescape(src), unescape(dst)
            if src.startswith(root):
                ops.append(("rename", src, dst))
        elif name in ("unlink", "unlinkat"):
            path = unescape(args[0] if name == "unlink" else args[1])
            if path.startswith(root):
                ops.append(("unlink", path))
        elif name in ("mkdir", "mkdirat"):
            path = unescape(args[0] if name == "mkdir" else args[1])
            if path.startswith(root):
                ops.append(("mkdir", path))
        elif name == "ftruncate" and int(args[0]) in fds:
            ops.append(("truncate_to", fds[int(args[0])]["path"], int(args[1])))
    return ops


class Disk:
    """What the file system holds after some operations: the names and data the running system
    sees, and the parts of them a power cut would keep for certain."""

    def __init__(self, files):
        self.names = {p: i for i, p in enumerate(sorted(files))}  # path -> inode
        self.data = {i: bytearray(files[p]) for p, i in self.names.items()}
        self.synced = {i: bytes(d) for i, d in self.data.items()}
        self.durable_names = dict(self.names)
        self.pending = []  # directory operations not yet covered by a directory fsync
        self.next_inode = len(self.names)
        self.opened = {}  # path a file was created as -> its inode, which a rename does not change

    def inode(self, path):
        return self.opened.get(path, self.names.get(path))

    def apply(self, op):
        kind, path = op[0], op[1]
        if kind == "create" and path not in self.names:
            ino = self.next_inode
            self.next_inode += 1
            self.data[ino] = bytearray()
            self.synced[ino] = b""
            self.names[path] = ino
            self.opened[path] = ino
            self.pending.append(("link", path, ino))
        elif kind == "trunc":
            self.data[self.inode(path)] = bytearray()
        elif kind == "truncate_to":
            d = self.data[self.inode(path)]
            del d[op[2]:]
        elif kind == "write":
            d = self.data[self.inode(path)]
            offset, data = op[2], op[3]
            if len(d) < offset:
                d.extend(b"\0" * (offset - len(d)))
            d[offset:offset + len(data)] = data
        elif kind == "fsync":
            ino = self.inode(path)
            self.synced[ino] = bytes(self.data[ino])
        elif kind == "dirsync":
            prefix = path.rstrip(b"/") + b"/"
            inside = lambda p: p.startswith(prefix) and b"/" not in p[len(prefix):]
            self.durable_names = {p: i for p, i in self.durable_names.items() if not inside(p)}
            self.durable_names.update({p: i for p, i in self.names.items() if inside(p)})
            self.pending = [d for d in self.pending if not inside(d[1])]
        elif kind == "rename":
            ino = self.names.pop(path)
            self.names[op[2]] = ino
            self.pending.append(("rename", path, op[2], ino))
        elif kind == "unlink":
            self.pending.append(("unlink", path, self.names.pop(path)))
        elif kind == "mkdir":
            pass  # the store's directories exist before the commits recorded here

    def crash_states(self):
        """Every (names -> bytes) a power cut now may leave, with how it came about."""
        states = []
        for keep in itertools.product((False, True), repeat=len(self.pending)):
            names, possible = dict(self.durable_names), True
            for kept, d in zip(keep, self.pending):
                if not kept:
                    continue
                if d[0] == "link":
                    names[d[1]] = d[2]
                elif d[0] == "rename":
                    if names.get(d[1]) != d[3]:
                        possible = False  # the rename of a name that never reached the disk
                        break
                    names[d[2]] = names.pop(d[1])
                elif d[0] == "unlink":
                    names.pop(d[1], None)
            if not possible:
                continue
            for variant in VARIANTS:
                files = {p: self.content(i, variant) for p, i in names.items()}
                states.append((files, "%s, %d of %d pending directory ops kept" % (variant, sum(keep), len(keep))))
        return states

    def content(self, ino, variant):
        now, synced = bytes(self.data[ino]), self.synced[ino]
        if now == synced or variant == "written":
            return now
        if variant == "synced":
            return synced
        if variant == "zeros":
            return synced + b"\0" * max(0, len(now) - len(synced))
        keep = len(synced) + (len(now) - len(synced)) // 2
        return now[:keep]


def snapshot(directory):
    files = {}
    for name in os.listdir(directory):
        with open(os.path.join(directory, name), "rb") as f:
            files[os.path.join(directory, name).encode()] = f.read()
    return files


def load(store_tool, state_dirs):
    results = []
    for i in range(0, len(state_dirs), 200):
        out = subprocess.run([store_tool, "load", *state_dirs[i:i + 200]], check=True, capture_output=True, text=True)
        results += [json.loads(line) for line in out.stdout.splitlines()]
    return results


def replay(ops, initial, old, new, work, store_tool):
    """Replays every prefix of ops onto initial; returns (distinct states, combinations, failures)."""
    disk = Disk(initial)
    # The commit is durable once the directory fsync after its rename returned.
    renamed_at = next((i for i, op in enumerate(ops) if op[0] == "rename"), None)
    durable_at = next((i for i, op in enumerate(ops) if op[0] == "dirsync" and renamed_at is not None
                       and i > renamed_at), None)
    candidates, seen, combinations = [], set(), 0
    for k in range(len(ops) + 1):
        if k > 0:
            disk.apply(ops[k - 1])
        # Acknowledged (the whole commit returned: the daemon replies after it) or durable: new only.
        must_be_new = k == len(ops) or (durable_at is not None and k > durable_at)
        for files, how in disk.crash_states():
            combinations += 1
            key = (must_be_new, tuple(sorted(files.items())))
            if key in seen:
                continue
            seen.add(key)
            candidates.append((k, must_be_new, files, how))
    dirs = []
    for n, (k, must_be_new, files, how) in enumerate(candidates):
        state = os.path.join(work, "s%05d" % n, "state")
        target = os.path.join(state, "calibrations")
        os.makedirs(target)
        for path, data in files.items():
            with open(os.path.join(target, os.path.basename(path.decode())), "wb") as f:
                f.write(data)
        dirs.append(state)
    failures = []
    for (k, must_be_new, files, how), result in zip(candidates, load(store_tool, dirs)):
        problem = None
        if result["rejected"]:
            problem = "rejected " + "; ".join(result["rejected"])[:200]
        elif result["id"] not in (old, new):
            problem = "loaded %s, neither old %s nor new %s" % (result["id"], old, new)
        elif must_be_new and result["id"] != new:
            problem = "the commit was acknowledged or durable, but %s loaded instead of %s" % (result["id"], new)
        if problem:
            failures.append("after %d of %d calls (%s): %s" % (k, len(ops), how, problem))
    shutil.rmtree(work)
    os.makedirs(work)
    return len(candidates), combinations, failures


def mutants(ops):
    """Wrong orders the model must catch: (name, ops)."""
    first = lambda kind: next(i for i, op in enumerate(ops) if op[0] == kind)
    out = []
    f = first("fsync")
    out.append(("file fsync dropped", ops[:f] + ops[f + 1:]))
    r = first("rename")
    d = next(i for i, op in enumerate(ops) if op[0] == "dirsync" and i > r)
    out.append(("directory fsync dropped", ops[:d] + ops[d + 1:]))
    moved = list(ops)
    moved.insert(f, moved.pop(r))
    out.append(("rename before the file fsync", moved))
    return out


def describe(op):
    base = lambda p: os.path.basename(p.decode())
    if op[0] == "write":
        return "write(%s, %d bytes at %d)" % (base(op[1]), len(op[3]), op[2])
    if op[0] == "rename":
        return "rename(%s -> %s)" % (base(op[1]), base(op[2]))
    return "%s(%s)" % (op[0], base(op[1]))


def run(count, store_tool, temp):
    """Seeds a store in temp, records and replays count commits; the exit status."""
    started = time.monotonic()
    state = os.path.join(temp, "state")
    calib_dir = os.path.join(state, "calibrations")
    work = os.path.join(temp, "states")
    os.makedirs(work)
    # kKeep (20) records, so that each commit also prunes the oldest one.
    subprocess.run([store_tool, "seed", state, "20", *PROBLEMS], check=True)
    total_states, total_combinations, failures, mutant_failures = 0, 0, [], {}
    for n in range(1, count + 1):
        initial = snapshot(calib_dir)
        old = json.loads(subprocess.run([store_tool, "load", state], check=True, capture_output=True,
                                        text=True).stdout)["id"]
        trace = os.path.join(temp, "trace.txt")
        out = subprocess.run(["strace", "-xx", "-s", "16777216", "-e", "trace=%file,%desc", "-o", trace,
                              store_tool, "commit", state], check=True, capture_output=True, text=True)
        new = json.loads(out.stdout)["id"]
        ops = record_ops(trace, calib_dir)
        if n == 1:
            print("the calls of one commit: " + ", ".join(describe(op) for op in ops))
        states, combos, fails = replay(ops, initial, old, new, work, store_tool)
        total_states += states
        total_combinations += combos
        failures += ["commit %d: %s" % (n, f) for f in fails]
        if n == 1 or n == count:
            for name, mutant in mutants(ops):
                m_states, _, m_fails = replay(mutant, initial, old, new, work, store_tool)
                mutant_failures.setdefault(name, [0, 0, ""])
                mutant_failures[name][0] += m_states
                mutant_failures[name][1] += len(m_fails)
                mutant_failures[name][2] = m_fails[0] if m_fails else ""
        if n % 10 == 0 or n == count:
            print("commit %d: %d states so far, %d failures" % (n, total_states, len(failures)), flush=True)
    for f in failures[:20]:
        print("FAIL " + f)
    print("power cut: %d commits, %d crash states loaded (%d prefix x directory-subset x data combinations), "
          "%d failures, %.0f s" % (count, total_states, total_combinations, len(failures),
                                   time.monotonic() - started))
    for name, (states, fails, example) in mutant_failures.items():
        print("mutant '%s' (first and last commit): %d states, %d caught%s" %
              (name, states, fails, (", e.g. " + example) if example else " -- NOT CAUGHT"))
    missed = [name for name, (_, fails, _) in mutant_failures.items() if fails == 0]
    return 0 if not failures and not missed else 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("count", nargs="?", type=int, default=100, help="commits recorded and replayed (default 100)")
    parser.add_argument("--build", default=os.path.join(ROOT, "build"), help="the build directory (default build)")
    parser.add_argument("--keep", action="store_true", help="keep the temp directory")
    args = parser.parse_args()
    if args.count < 1:
        parser.error("count: expected at least 1")
    store_tool = os.path.join(args.build, "soak", "fieldtrack-soak-store")
    if not os.access(store_tool, os.X_OK) or shutil.which("strace") is None:
        print("power_cut.py: needs %s (cmake --build) and strace" % store_tool, file=sys.stderr)
        return 2
    temp = tempfile.mkdtemp(prefix="fieldtrack-power-cut-")
    try:
        return run(args.count, store_tool, temp)
    finally:
        if args.keep:
            print("kept " + temp)
        else:
            shutil.rmtree(temp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
