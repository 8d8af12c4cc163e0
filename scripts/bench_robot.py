#!/usr/bin/python3
"""What the robot side costs on a robot, for docs/BENCHMARKS.md (scripts/bench_e2e.py renders it):
instructions per vision cycle and per controller cycle, counted on the real processes of a
lockstep run of the paper's hexagon (config/scenarios/5_2_hexagon.yaml, rendered): on x86-64
under valgrind's callgrind, on the AArch64 and ARMv5TE (armel) builds under qemu-user from its
own execution log (`-d in_asm,exec,nochain`); peak resident memory of shoal-vision and
shoal-controller; the stripped binaries' sizes, the .deb's per architecture (scripts/make-deb.sh)
and the installed size with dependencies on a bare Debian 12 arm64 root; and an estimate of the
cycle time on a Raspberry Pi Zero W and a Pi Zero 2 W from those counts. Writes
bench-results/robot.json. A part that cannot be measured here (no cross build, no network for
apt, not root) is recorded as such, with the reason, and the rest goes on.

  /usr/bin/python3 scripts/bench_robot.py [--build build] [--out bench-results/robot.json]
                                          [--duration 20] [--quick]

Python 3 standard library only. The cores' counts repeat exactly for the same binaries, scenario
and seed (lockstep), the whole processes' nearly (their event loops do some work by the wall
clock): every figure comes from one run.
"""
import argparse
import datetime
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIO = os.path.join(ROOT, "config", "scenarios", "5_2_hexagon.yaml")
PROGRAMS = ["shoal-camera", "shoal-vision", "shoal-controller", "shoal-robot"]
MINBASE = "/var/cache/shoal/bookworm-arm64-minbase"
TIME = "/usr/bin/time" if os.access("/usr/bin/time", os.X_OK) else None  # GNU time: ru_maxrss
PAPER_CYCLE_S = 0.2  # the paper's perception cycle

# The builds per Debian architecture: directory (amd64: the host build, or --amd64-build),
# qemu-user emulator and the CPU it emulates (the board's: the libraries choose their code by
# the CPU's features, e.g. glibc's memcpy), strip.
ARCHES = {
    "amd64": {"dir": None, "qemu": None, "cpu": None, "strip": "strip"},
    "arm64": {"dir": "build-robot-arm64", "qemu": "qemu-aarch64-static", "cpu": "cortex-a53",
              "strip": "aarch64-linux-gnu-strip"},
    "armel": {"dir": "build-robot-armel", "qemu": "qemu-arm-static", "cpu": "arm1176",
              "strip": "arm-linux-gnueabi-strip"},
}

# The per-cycle entries: the pure cores and the nodes' cycle around them (which adds the
# messages out). callgrind reports demangled names, qemu's log the symbol table's (mangled).
VISION_FUNCS = {
    "process": ("shoal::vision::Vision::process(", "_ZN5shoal6vision6Vision7processE"),
    # (reached by a tail call from its std::function, whose return qemu's log cannot place)
    "emit": ("shoal::vision::VisionNode::emit(", None),
    "loop": ("void shoal::run_on_bus<shoal::vision::VisionNode>(", None),
}
CONTROLLER_FUNCS = {
    "step": ("shoal::controller::Controller::step(", "_ZN5shoal10controller10Controller4stepE"),
    "node_step": ("shoal::controller::ControllerNode::step(",
                  "_ZN5shoal10controller14ControllerNode4stepE"),
    "loop": ("void shoal::run_on_bus<shoal::controller::ControllerNode>(", None),
}

# The estimate's assumptions, not measurements: instructions per clock (IPC) of one core on
# this code (in-order cores; integer, branchy code with image rows streamed through small
# caches), a central value and a range. Clock: the boards' default maximum.
BOARDS = [
    {"board": "Raspberry Pi Zero W", "cpu": "ARM1176JZF-S (ARMv6), 1 core", "clock_hz": 1.0e9,
     "build": "armel", "ipc": 0.5, "ipc_range": [0.3, 0.7],
     "why": "a single-issue, in-order, 8-stage pipeline (at most 1 instruction per clock), "
            "16 KiB L1 caches, SDRAM on the order of 100 clocks away and simple branch "
            "prediction: about half its peak on this code, assumed"},
    {"board": "Raspberry Pi Zero 2 W", "cpu": "Cortex-A53 (ARMv8-A), 4 cores", "clock_hz": 1.0e9,
     "build": "arm64", "ipc": 0.8, "ipc_range": [0.6, 1.0],
     "why": "in-order and dual-issue (at most 2 per clock), 32 KiB L1 and 512 KiB L2 "
            "caches: below 1 on integer, branchy code, assumed"},
]

VISION_ARGS = ('--robot $SHOAL_ROBOT_ID --config "$SHOAL_SCENARIO" --lcm-url "$SHOAL_LCM_URL" '
               '--robot-bus $SHOAL_ROBOT_BUS')
CONTROLLER_ARGS = ('--robot $SHOAL_ROBOT_ID --scenario "$SHOAL_SCENARIO" --lcm-url '
                   '"$SHOAL_LCM_URL" --robot-bus $SHOAL_ROBOT_BUS --seed $SHOAL_SEED')


def log(msg):
    print(f"bench_robot: {msg}", flush=True)


def rel(path):
    return os.path.relpath(path, ROOT) if path.startswith(ROOT + os.sep) else path


# ---------------------------------------------------------------------------------------------
# qemu's execution log


class QemuTrace:
    """Instructions executed, from qemu-user's `-d in_asm,exec,nochain` log: every translated
    block (TB) is logged once with its guest instructions (in_asm), every execution of one as a
    `Trace` line (nochain: no block jumps straight to the next, so none goes unlogged). Blocks
    are keyed by their host code pointer, learnt from the first execution after translation (one
    pc may have several blocks). For each function of `marks` (a mangled-name prefix): the
    instructions of every call, callees included, from the entry block (the first block
    translated under its name) to the block at the return address (just past the caller's last
    block, which must end in a call: an entry by a jump, a tail call, is counted in
    `tail_entries` and not measured), and the running count at each entry."""

    BLOCK = re.compile(rb"^IN:[^\n]*\n(?:0x[^\n]*\n)*", re.M)
    TRACE = re.compile(rb"^Trace (\d+): (\S+) \[[0-9a-f]+/([0-9a-f]+)/", re.M)
    INSN = re.compile(rb"^0x([0-9a-f]+):\s+([0-9a-f]+)\s+(\S+)", re.M)
    CALLS = re.compile(rb"^(bl|blr|blx)(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)?$")

    def __init__(self, marks):
        self.marks = {k: p.encode() for k, p in marks.items()}
        self.total = 0
        self.ntab = {}  # host pointer -> instructions
        self.htab = {}  # host pointer -> (pc, pc just past its last instruction, ends in a call)
        self.pending = {}  # pc -> (instructions, end pc, call): translated, not executed yet
        self.pc2hosts = {}
        self.entry_pc = {}  # mark -> pc of its entry
        self.entry_hosts = {}  # host pointer -> [marks it is the entry of]
        self.returns = {}  # pc -> [marks whose open call returns there]
        self.events = {}  # host pointers to look at: entries, and returns of open calls
        self.open = {}  # mark -> count at its entry
        self.calls = {k: [] for k in self.marks}
        self.entries_at = {k: [] for k in self.marks}
        self.tail_entries = {k: 0 for k in self.marks}
        self.unknown = 0
        self.cpus = set()
        self._prev = None
        self._buf = b""

    def feed(self, chunk):
        data = self._buf + chunk
        cut = data.rfind(b"\n") + 1
        blk = data.rfind(b"IN:", 0, cut)
        if blk >= 0 and data.find(b"\n\n", blk) < 0:
            cut = blk  # a block that goes on in the next chunk
        self._buf = data[cut:]
        pos = 0
        for m in self.BLOCK.finditer(data, 0, cut):
            self._traces(data, pos, m.start())
            self._block(m.group(0))
            pos = m.end()
        self._traces(data, pos, cut)

    def finish(self):
        data, self._buf = self._buf, b""
        if data:
            self.feed(data + b"\n\n")
            self._buf = b""

    def _block(self, text):
        first, _, body = text.partition(b"\n")
        sym = first[3:].strip()
        insns = self.INSN.findall(body)
        if not insns:
            return
        pc = int(insns[0][0], 16)
        end = int(insns[-1][0], 16) + len(insns[-1][1]) // 2
        self.pending[pc] = (len(insns), end, bool(self.CALLS.match(insns[-1][2])))
        for k, prefix in self.marks.items():
            # The function itself: not a clone of it (NAME.constprop.0, NAME.isra.0).
            if sym.startswith(prefix) and b"." not in sym and k not in self.entry_pc:
                self.entry_pc[k] = pc  # a function first runs from its entry

    def _traces(self, data, start, stop):
        ntab, events = self.ntab, self.events
        total, prev = self.total, self._prev
        for cpu, h, pcx in self.TRACE.findall(data, start, stop):
            n = ntab.get(h)
            if n is None:
                n = self._resolve(h, pcx, cpu)
                if n is None:
                    self.unknown += 1
                    continue
            if h in events:
                self.total = total
                self._event(h, prev)
            total += n
            prev = h
        self.total, self._prev = total, prev

    def _resolve(self, h, pcx, cpu):
        pc = int(pcx, 16)
        p = self.pending.pop(pc, None)
        if p is None:
            return None
        self.cpus.add(cpu.decode())
        self.ntab[h] = p[0]
        self.htab[h] = (pc, p[1], p[2])
        self.pc2hosts.setdefault(pc, []).append(h)
        for k, e in self.entry_pc.items():
            if e == pc:
                self.entry_hosts.setdefault(h, []).append(k)
        self._arm(pc)
        return p[0]

    def _arm(self, pc):
        for h in self.pc2hosts.get(pc, []):
            if pc in self.returns or h in self.entry_hosts:
                self.events[h] = True
            else:
                self.events.pop(h, None)

    def _event(self, h, prev):
        pc = self.htab[h][0]
        if pc in self.returns:
            for k in self.returns.pop(pc):
                self.calls[k].append(self.total - self.open.pop(k))
            self._arm(pc)
        for k in self.entry_hosts.get(h, []):
            if k in self.open or prev is None:
                continue
            self.entries_at[k].append(self.total)
            _, ret, call = self.htab[prev]
            if not call:
                self.tail_entries[k] += 1
                continue
            self.open[k] = self.total
            self.returns.setdefault(ret, []).append(k)
            self._arm(ret)

    def result(self):
        out = {"total": self.total, "unknown_blocks": self.unknown, "threads": len(self.cpus)}
        for k in self.marks:
            c, at = self.calls[k], self.entries_at[k]
            out[k] = {"calls": len(c), "per_call": sum(c) / len(c) if c else None,
                      "first_call": c[0] if c else None, "tail_entries": self.tail_entries[k]}
            # The whole process per cycle: from the first entry to the last, over the cycles in
            # between (start-up and exit left out).
            if len(at) >= 2:
                out[k]["process_per_cycle"] = (at[-1] - at[0]) / (len(at) - 1)
        return out


def count_trace_main(fifo, marks, out):
    """--count-trace: reads a qemu log from `fifo` to its end and writes QemuTrace.result()."""
    q = QemuTrace(dict(m.split("=", 1) for m in marks.split(",")))
    fd = os.open(fifo, os.O_RDONLY)
    try:
        import fcntl
        fcntl.fcntl(fd, 1031, 1 << 20)  # F_SETPIPE_SZ: fewer, larger reads
    except (OSError, ImportError):
        pass
    with os.fdopen(fd, "rb", buffering=0) as f:
        while True:
            b = f.read(1 << 20)
            if not b:
                break
            q.feed(b)
    q.finish()
    with open(out, "w") as f:
        json.dump(q.result(), f)


# ---------------------------------------------------------------------------------------------
# Runs


def snapshot(build, dst):
    """Copies of build/bin's programs: the build dir is shared, a rebuild may be under way."""
    os.makedirs(dst, exist_ok=True)
    for b in ("shoal-sim", "shoal-run", "shoal-vision", "shoal-controller", "shoal-netns"):
        for _ in range(60):
            try:
                shutil.copy2(os.path.join(build, "bin", b), os.path.join(dst, b))
                break
            except OSError:
                time.sleep(5)
        else:
            sys.exit(f"bench_robot: cannot copy {build}/bin/{b} (build first: make build)")
    return dst


def lockstep(bin_dir, out, duration, vision=None, controller=None):
    """One lockstep run of the hexagon in a private network namespace, with `vision` and
    `controller` ({id or '*': command}) in place of robots' programs. Returns (exit status,
    shoal-run's output, the run's procs directory)."""
    cmd = [os.path.join(bin_dir, "shoal-netns"), os.path.join(bin_dir, "shoal-run"),
           "--scenario", SCENARIO, "--duration", str(duration), "--out", out, "--quiet",
           "--handshake-timeout", "300", "--response-timeout", "300",
           # Images as image_t messages, as shoal-camera sends them on a robot (and the only way
           # they reach an armel vision: no shared-memory frames without 64-bit atomics).
           "--image-transport", "udp"]
    for flag, cmds in (("--vision", vision or {}), ("--controller", controller or {})):
        for rid, c in cmds.items():
            cmd += [flag, f"{rid}={c}"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    procs = [os.path.join(out, d) for d in os.listdir(out) if d.endswith(".procs")] \
        if os.path.isdir(out) else []
    return p.returncode, p.stdout + p.stderr, procs[0] if len(procs) == 1 else None


def node_cycles(procs):
    """{('vision'|'controller', robot id): cycles} from the nodes' end-of-run lines."""
    out = {}
    for fn in os.listdir(procs):
        if not fn.endswith(".log"):
            continue
        text = open(os.path.join(procs, fn), errors="replace").read()
        for m in re.finditer(r"shoal-vision: robot (\d+): (\d+) cycles", text):
            out[("vision", int(m.group(1)))] = int(m.group(2))
        for m in re.finditer(r"shoal-controller: robot (\d+) \((\w+)\): (\d+) cycles", text):
            out[("controller", int(m.group(1)))] = int(m.group(3))
    return out


def run_events(text):
    return [ln.strip() for ln in text.splitlines()
            if "silent for" in ln or "did not answer" in ln or "FAILED" in ln][:5]


# ---------------------------------------------------------------------------------------------
# 1. x86-64: callgrind


def callgrind_inclusive(path):
    """{function: inclusive Ir} and the program total, read from callgrind's output file: a
    function's own cost lines, wherever their source (inlined headers too), plus the costs of
    the calls it makes to other functions. (callgrind_annotate --inclusive lists a function once
    per source file, and the same file under two spellings, which would be counted twice.)"""
    names, incl, total = {}, {}, None
    fn = cfn = None
    in_call = False

    def name(text):
        text = text.strip()
        m = re.match(r"^\((\d+)\)(?: (.*))?$", text)
        if not m:
            return text
        if m.group(2) is not None:
            names[m.group(1)] = m.group(2)
        return names.get(m.group(1), text)
    with open(path, errors="replace") as f:
        for line in f:
            c0 = line[:1]
            if c0.isdigit() or c0 in "+-*":
                parts = line.split()
                cost = int(parts[1]) if len(parts) > 1 else 0
                if in_call:
                    in_call = False
                    if cfn == fn:
                        continue  # a recursive call: its cost is in the function's own lines
                incl[fn] = incl.get(fn, 0) + cost
            elif line.startswith("fn="):
                fn = name(line[3:])
            elif line.startswith("cfn="):
                cfn = name(line[4:])
            elif line.startswith("calls="):
                in_call = True
            elif line.startswith(("summary:", "totals:")):
                total = int(line.split()[1])
    return total, incl


def pick(funcs, prefix):
    """The inclusive Ir of the function whose name begins with `prefix` (up to its argument
    list's opening parenthesis): that function itself, not a lambda defined in it."""
    def same(name):
        if not name.startswith(prefix):
            return False
        depth = 0
        for i in range(len(prefix) - 1, len(name)):
            depth += {"(": 1, ")": -1}.get(name[i], 0)
            if depth == 0:
                return name[i + 1:].strip() in ("", "const")
        return False
    return sum(v for k, v in funcs.items() if same(k)) or None


def x86_counts(bin_dir, tmp, duration):
    if not shutil.which("valgrind"):
        raise RuntimeError("valgrind is not installed (Debian: apt-get install valgrind)")
    cg = os.path.join(tmp, "callgrind")
    os.makedirs(cg)
    vg = "valgrind --tool=callgrind --callgrind-out-file=" + cg + "/{0}.%q{{SHOAL_ROBOT_ID}}.out"
    t0 = time.monotonic()
    rc, text, procs = lockstep(
        bin_dir, os.path.join(tmp, "out-callgrind"), duration,
        vision={"*": vg.format("vision") + f" {bin_dir}/shoal-vision {VISION_ARGS}"},
        controller={"*": vg.format("controller") +
                    f" {bin_dir}/shoal-controller {CONTROLLER_ARGS}"})
    if procs is None:
        raise RuntimeError(f"the callgrind run failed (status {rc})\n{text[-600:]}")
    cycles = node_cycles(procs)
    res = {"duration_s": duration, "wall_s": time.monotonic() - t0, "exit": rc,
           "events": run_events(text), "vision": {}, "controller": {}}
    for fn in sorted(os.listdir(cg)):
        role, rid = fn.split(".")[0], int(fn.split(".")[1])
        total, funcs = callgrind_inclusive(os.path.join(cg, fn))
        n = cycles.get((role, rid))
        table = VISION_FUNCS if role == "vision" else CONTROLLER_FUNCS
        e = {"cycles": n, "total": total}
        for k, (demangled, _) in table.items():
            e[k] = pick(funcs, demangled)
        res[role][str(rid)] = e
    if not res["vision"] or not res["controller"]:
        raise RuntimeError(f"callgrind wrote no profiles (status {rc})\n{text[-600:]}")
    return res


# ---------------------------------------------------------------------------------------------
# 2. ARM: qemu's own log


def arm_counts(arch, bin_dir, tmp, duration):
    a = ARCHES[arch]
    bdir = os.path.join(ROOT, a["dir"])
    sysroot, robot_bin = os.path.join(bdir, "sysroot"), os.path.join(bdir, "bin")
    for p in ("shoal-vision", "shoal-controller"):
        if not os.access(os.path.join(robot_bin, p), os.X_OK):
            raise RuntimeError(f"{rel(robot_bin)}/{p} not built")
    if not shutil.which(a["qemu"]):
        raise RuntimeError(f"{a['qemu']} not on PATH")
    # Copies of the programs: a cross build may be rebuilt meanwhile.
    snap = os.path.join(tmp, arch)
    os.makedirs(snap)
    for p in ("shoal-vision", "shoal-controller"):
        shutil.copy2(os.path.join(robot_bin, p), snap)
    procs_out, counters, fifos = {}, {}, {}
    for role, table in (("vision", VISION_FUNCS), ("controller", CONTROLLER_FUNCS)):
        fifos[role] = os.path.join(tmp, f"{arch}-{role}.fifo")
        os.mkfifo(fifos[role])
        marks = ",".join(f"{k}={m}" for k, (_, m) in table.items() if m)
        procs_out[role] = os.path.join(tmp, f"{arch}-{role}.json")
        counters[role] = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), "--count-trace", fifos[role],
             "--marks", marks, "--trace-out", procs_out[role]])
    q = f"{a['qemu']} -cpu {a['cpu']} -L {sysroot} -d in_asm,exec,nochain -D"
    rss = {r: os.path.join(tmp, f"{arch}-{r}.rss") for r in fifos}
    timed = {r: f"{TIME} -f %M -o {rss[r]} " if TIME else "" for r in fifos}
    t0 = time.monotonic()
    rc, text, procs = lockstep(
        bin_dir, os.path.join(tmp, f"out-{arch}"), duration,
        vision={1: f"{timed['vision']}{q} {fifos['vision']} {snap}/shoal-vision {VISION_ARGS}"},
        controller={1: f"{timed['controller']}{q} {fifos['controller']} "
                       f"{snap}/shoal-controller {CONTROLLER_ARGS}"})
    wall = time.monotonic() - t0
    res = {"duration_s": duration, "wall_s": wall, "exit": rc, "events": run_events(text),
           "robot": 1, "qemu": f"{a['qemu']} -cpu {a['cpu']}"}
    for role, p in counters.items():
        try:
            p.wait(timeout=120)
        except subprocess.TimeoutExpired:
            # Never opened by qemu (it did not start): an empty log ends the reader.
            try:
                os.close(os.open(fifos[role], os.O_WRONLY | os.O_NONBLOCK))
                p.wait(timeout=60)
            except (OSError, subprocess.TimeoutExpired):
                p.kill()
                p.wait()
    cycles = node_cycles(procs) if procs else {}
    for role in fifos:
        try:
            with open(procs_out[role]) as f:
                r = json.load(f)
        except (OSError, ValueError):
            raise RuntimeError(f"no count from qemu's log of shoal-{role} (status {rc})\n"
                               f"{text[-600:]}")
        r["cycles"] = cycles.get((role, 1))
        try:
            r["peak_rss_kb"] = int(open(rss[role]).read().split()[-1])
        except (OSError, ValueError, IndexError):
            r["peak_rss_kb"] = None
        res[role] = r
    return res


# ---------------------------------------------------------------------------------------------
# 3. Memory


def native_memory(bin_dir, tmp, duration):
    if not TIME:
        raise RuntimeError("/usr/bin/time is not installed (Debian: apt-get install time)")
    d = os.path.join(tmp, "rss")
    os.makedirs(d)
    t = TIME + " -f %M -o " + d + "/{0}.$SHOAL_ROBOT_ID"
    rc, text, procs = lockstep(
        bin_dir, os.path.join(tmp, "out-rss"), duration,
        vision={"*": t.format("vision") + f" {bin_dir}/shoal-vision {VISION_ARGS}"},
        controller={"*": t.format("controller") + f" {bin_dir}/shoal-controller {CONTROLLER_ARGS}"})
    res = {"duration_s": duration, "exit": rc, "vision": {}, "controller": {}}
    for fn in os.listdir(d):
        role, rid = fn.split(".")
        try:
            res[role][rid] = int(open(os.path.join(d, fn)).read().split()[-1])
        except (ValueError, IndexError):
            pass
    if not res["vision"]:
        raise RuntimeError(f"no peak RSS recorded (status {rc})\n{text[-600:]}")
    return res


def startup_memory(arch, prog, tmp):
    """Peak RSS (kB) of `prog --help`: the program and its libraries loaded, nothing run;
    under qemu for ARM (what the emulator adds shows beside the native figure)."""
    if arch == "amd64":
        cmd = [os.path.join(tmp, "bin", prog), "--help"]
    else:
        a = ARCHES[arch]
        bdir = os.path.join(ROOT, a["dir"])
        cmd = [a["qemu"], "-cpu", a["cpu"], "-L", os.path.join(bdir, "sysroot"),
               os.path.join(bdir, "bin", prog), "--help"]
    if not TIME:
        return None
    p = subprocess.run([TIME, "-f", "%M"] + cmd, capture_output=True, text=True)
    try:
        return int(p.stderr.strip().split()[-1])
    except (ValueError, IndexError):
        return None


def build_info(build):
    """When the robot programs of a build were linked, and whether a source they are built from
    changed since (a build older than the tree measures older code)."""
    progs = [os.path.join(build, "bin", p) for p in ("shoal-vision", "shoal-controller")]
    if not all(os.path.isfile(p) for p in progs):
        return None
    built = min(os.path.getmtime(p) for p in progs)
    newest = 0.0
    for d in ("src/common", "src/vision", "src/controller", "lcmtypes"):
        for dirpath, _, files in os.walk(os.path.join(ROOT, d)):
            for f in files:
                if f.endswith((".cc", ".h", ".lcm", ".in")):
                    newest = max(newest, os.path.getmtime(os.path.join(dirpath, f)))
    for f in ("apps/shoal-vision.cc", "apps/shoal-controller.cc"):
        newest = max(newest, os.path.getmtime(os.path.join(ROOT, f)))
    fmt = lambda t: datetime.datetime.fromtimestamp(t).astimezone().strftime("%Y-%m-%d %H:%M")
    return {"build": rel(build), "linked": fmt(built), "sources_newer": newest > built + 1,
            "newest_source": fmt(newest)}


# ---------------------------------------------------------------------------------------------
# 4. Sizes


def arch_build(arch, amd64_build):
    return amd64_build if arch == "amd64" else os.path.join(ROOT, ARCHES[arch]["dir"])


def binary_sizes(arch, build, tmp):
    a = ARCHES[arch]
    out = {}
    d = os.path.join(tmp, "strip-" + arch)
    os.makedirs(d, exist_ok=True)
    for p in PROGRAMS:
        src = os.path.join(build, "bin", p)
        if not os.path.isfile(src):
            out[p] = None
            continue
        dst = os.path.join(d, p)
        shutil.copy2(src, dst)
        s = subprocess.run([a["strip"], "--strip-unneeded", dst], capture_output=True, text=True)
        out[p] = {"unstripped": os.path.getsize(src),
                  "stripped": os.path.getsize(dst) if s.returncode == 0 else None}
    return out


def make_deb(arch, build, tmp):
    """scripts/make-deb.sh on a copy of the build's programs (its own tree: the build dir is
    shared); {file, bytes, installed_kb, depends} or {error}."""
    missing = [p for p in PROGRAMS if not os.access(os.path.join(build, "bin", p), os.X_OK)]
    if missing:
        return {"error": f"{rel(build)} has no {', '.join(missing)}"}
    stage = os.path.join(tmp, "deb-" + arch)
    os.makedirs(os.path.join(stage, "bin"))
    shutil.copy2(os.path.join(build, "CMakeCache.txt"), stage)
    for p in PROGRAMS:
        shutil.copy2(os.path.join(build, "bin", p), os.path.join(stage, "bin"))
    if os.path.isdir(os.path.join(build, "sysroot")):
        os.symlink(os.path.join(build, "sysroot"), os.path.join(stage, "sysroot"))
    p = subprocess.run(["bash", os.path.join(ROOT, "scripts", "make-deb.sh"), arch, stage],
                       capture_output=True, text=True)
    debs = [f for f in os.listdir(stage) if f.endswith(".deb")]
    if p.returncode != 0 or len(debs) != 1:
        err = (p.stderr.strip().splitlines() or ["?"])[-1].replace(stage, rel(build))
        return {"error": "make-deb.sh failed: " + err}
    deb = os.path.join(stage, debs[0])
    field = lambda k: subprocess.run(["dpkg-deb", "-f", deb, k], capture_output=True,
                                     text=True).stdout.strip()
    return {"file": debs[0], "path": deb, "bytes": os.path.getsize(deb),
            "installed_kb": int(field("Installed-Size") or 0), "depends": field("Depends")}


def apt_closure(root, args):
    """[(package, version)] that `apt-get install -s ARGS` would add in the chroot `root`."""
    p = subprocess.run(["chroot", root, "apt-get", "install", "-s", "-q"] + args,
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("apt-get install -s " + " ".join(args) + ": " +
                           (p.stderr.strip().splitlines() or ["?"])[-1])
    return re.findall(r"^Inst (\S+) \((\S+)", p.stdout, re.M)


def installed_kb(root, pkgs):
    """{package: Installed-Size in KiB} from the chroot's package lists."""
    p = subprocess.run(["chroot", root, "apt-cache", "show", "--no-all-versions"] +
                       [f"{n}={v}" for n, v in pkgs], capture_output=True, text=True)
    sizes, name = {}, None
    for line in p.stdout.splitlines():
        if line.startswith("Package: "):
            name = line.split()[1]
        elif line.startswith("Installed-Size: ") and name:
            sizes[name] = int(line.split()[1])
    return sizes


def installed_size(deb, tmp, quick):
    """The .deb installed with its dependencies on a bare Debian 12 arm64 (a copy of MINBASE):
    apt's resolution of what it adds (apt-get install -s, after apt-get update, which needs the
    network), and the sum of those packages' Installed-Size."""
    if os.geteuid() != 0:
        return {"error": "needs root (chroot into a copy of the Debian 12 arm64 root)"}
    if not os.path.isdir(os.path.join(MINBASE, "var", "lib", "dpkg")):
        return {"error": f"no bare Debian 12 arm64 root at {MINBASE}"}
    root = os.path.join(tmp, "minbase")
    subprocess.run(["cp", "-a", MINBASE, root], check=True)
    base_pkgs = len(subprocess.run(["chroot", root, "dpkg-query", "-W", "-f=${Package}\n"],
                                   capture_output=True, text=True).stdout.split())
    base_kb = sum(int(x) for x in subprocess.run(
        ["chroot", root, "dpkg-query", "-W", "-f=${Installed-Size}\n"], capture_output=True,
        text=True).stdout.split() if x.isdigit())
    shutil.copy2(deb["path"], os.path.join(root, "tmp"))
    p = subprocess.run(["chroot", root, "apt-get", "update", "-q", "-o", "Acquire::Retries=1",
                        "-o", "Acquire::http::Timeout=30"], capture_output=True, text=True)
    if p.returncode != 0 or "Err:" in p.stdout:
        err = [ln for ln in (p.stdout + p.stderr).splitlines() if "Err" in ln or "E:" in ln]
        return {"error": "apt-get update failed in the copy of the root (no network?): " +
                (err[-1] if err else "?").strip()}
    local = "/tmp/" + deb["file"]
    res = {"root": MINBASE, "base_packages": base_pkgs, "base_kb": base_kb, "variants": {}}
    for name, extra in (("default", []), ("no-recommends", ["--no-install-recommends"])):
        pkgs = [(n, v) for n, v in apt_closure(root, extra + [local]) if n != "shoal-robot"]
        sizes = installed_kb(root, pkgs)
        top = sorted(sizes.items(), key=lambda kv: -kv[1])[:8]
        res["variants"][name] = {"packages": len(pkgs), "deps_kb": sum(sizes.values()),
                                 "missing_sizes": len(pkgs) - len(sizes),
                                 "total_kb": sum(sizes.values()) + deb["installed_kb"],
                                 "largest": top}
    if not quick:
        # What each direct dependency brings alone (with its Recommends: apt's default).
        alone = {}
        for dep in [d.strip().split()[0] for d in deb["depends"].split(",")]:
            try:
                pkgs = apt_closure(root, [dep])
            except RuntimeError:
                continue
            alone[dep] = {"packages": len(pkgs), "kb": sum(installed_kb(root, pkgs).values())}
        res["each_dependency"] = alone
    return res


# ---------------------------------------------------------------------------------------------
# 5. The estimate


def estimate(x86, arm):
    """Cycle time per board from instructions per cycle (vision + controller of one follower,
    the whole process per cycle) and the assumed IPC and clock."""
    rows = []
    for b in BOARDS:
        a = arm.get(b["build"]) or {}
        if "vision" in a and a["vision"]["process"].get("process_per_cycle") and \
                a["controller"]["step"].get("process_per_cycle"):
            vis = a["vision"]["process"]["process_per_cycle"]
            ctl = a["controller"]["step"]["process_per_cycle"]
            source = f"qemu count of the {b['build']} build"
        elif "error" not in x86:
            v1, c1 = x86["vision"]["1"], x86["controller"]["1"]
            vis, ctl = v1["loop"] / v1["cycles"], c1["loop"] / c1["cycles"]
            source = (f"x86-64 callgrind count, assumed the same for {b['build']} (not counted "
                      f"there: {a.get('error', '?')})")
        else:
            raise RuntimeError("no instruction counts")
        instr = vis + ctl
        t = lambda ipc: instr / (ipc * b["clock_hz"])
        rows.append(dict(b, vision_instr=vis, controller_instr=ctl, instr=instr, source=source,
                         cycle_s=t(b["ipc"]), cycle_s_range=[t(b["ipc_range"][1]),
                                                            t(b["ipc_range"][0])],
                         share_of_period=t(b["ipc"]) / PAPER_CYCLE_S))
    return rows


# ---------------------------------------------------------------------------------------------


def part(res, key, fn, *args, label=None):
    t0 = time.monotonic()
    try:
        res[key] = fn(*args)
    except Exception as e:  # a part that cannot be measured here says why; the rest goes on
        lines = str(e).strip().splitlines() or [repr(e)]
        res[key] = {"error": lines[0], "detail": "\n".join(lines[1:])[-800:]}
    log(f"{label or key}: {time.monotonic() - t0:.0f} s" +
        (f" (not measured: {res[key]['error']})" if isinstance(res[key], dict) and
         "error" in res[key] else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--amd64-build", default=None,
                    help="the build packaged for amd64 (default: build-robot-amd64 or "
                         "build-robot if present, else --build)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench-results", "robot.json"))
    ap.add_argument("--duration", type=float, default=20.0,
                    help="simulated s of the counted runs (callgrind, qemu)")
    ap.add_argument("--quick", action="store_true", help="shorter runs (10 s), no breakdown of "
                    "the installed size by dependency")
    ap.add_argument("--count-trace", help=argparse.SUPPRESS)
    ap.add_argument("--marks", help=argparse.SUPPRESS)
    ap.add_argument("--trace-out", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.count_trace:
        return count_trace_main(a.count_trace, a.marks, a.trace_out)
    if a.quick:
        a.duration = min(a.duration, 10.0)
    build = os.path.abspath(a.build)
    amd64 = a.amd64_build or next((os.path.join(ROOT, d) for d in ("build-robot-amd64",
                                                                   "build-robot")
                                   if os.path.isdir(os.path.join(ROOT, d, "bin"))), build)
    t_start = time.monotonic()
    res = {"scenario": rel(SCENARIO), "seed": 1, "paper_cycle_s": PAPER_CYCLE_S,
           "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
           "command": f"/usr/bin/python3 scripts/bench_robot.py --build {rel(build)} --out "
                      f"{rel(os.path.abspath(a.out))}" + (" --quick" if a.quick else ""),
           "duration_s": a.duration}
    tmp = tempfile.mkdtemp(prefix="shoal-bench-robot-")
    try:
        res["builds"] = {arch: build_info(build if arch == "amd64" else
                                          os.path.join(ROOT, ARCHES[arch]["dir"]))
                         for arch in ARCHES}
        bin_dir = snapshot(build, os.path.join(tmp, "bin"))
        part(res, "x86", x86_counts, bin_dir, tmp, a.duration, label="callgrind count x86-64")
        res["arm"] = {}
        for arch in ("arm64", "armel"):
            part(res["arm"], arch, arm_counts, arch, bin_dir, tmp, a.duration,
                 label=f"qemu count {arch}")
        part(res, "memory", native_memory, bin_dir, tmp, a.duration, label="peak RSS x86-64")
        res["startup_memory"] = {
            arch: {p: startup_memory(arch, p, tmp) for p in ("shoal-vision", "shoal-controller")}
            for arch in ("amd64", "arm64", "armel")
            if arch == "amd64" or "error" not in res["arm"].get(arch, {"error": 1})}
        res["sizes"], res["debs"] = {}, {}
        for arch in ARCHES:
            b = arch_build(arch, amd64)
            part(res["sizes"], arch, lambda: {"build": rel(b),
                                              "programs": binary_sizes(arch, b, tmp)},
                 label=f"sizes {arch}")
            part(res["debs"], arch, make_deb, arch, b, tmp, label=f"package {arch}")
        deb = res["debs"].get("arm64", {})
        if "error" in deb:
            res["installed"] = {"error": "no arm64 package: " + deb["error"]}
        else:
            part(res, "installed", installed_size, deb, tmp, a.quick,
                 label="installed size on Debian 12 arm64")
        for d in res["debs"].values():
            d.pop("path", None)
        part(res, "estimate", estimate, res["x86"], res["arm"])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    res["elapsed_s"] = time.monotonic() - t_start
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    log(f"wrote {a.out} in {res['elapsed_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
