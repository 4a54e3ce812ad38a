#!/usr/bin/env python3
"""Size and worst-case stack report of the Cortex-M4F flight image (make arm).

Size: arm-none-eabi-size (Berkeley: text = code + read-only data incl. the vector table and the
braking table; data = initialised RAM; bss = zeroed RAM), checked against the targets.

Worst-case stack (method, docs/reliability.md):
  1. Frame of every function. For the code we compile (fsw and tools/arm) the compiler's own
     figure from -fstack-usage (*.su: bytes, "static" when fixed). For the library code linked
     in (newlib libm/libc, libgcc's soft-float double routines) there is no .su: the frame is
     read from the disassembly: the largest running total of push/stmdb sp! (4 bytes a
     register), vpush (4 bytes an s-register) and sub sp (its immediate), less pop/vpop/add sp,
     over the body. That reading is checked against every .su figure we have (the report prints
     the agreement).
  2. Call graph of the linked image from the disassembly (arm-none-eabi-objdump -d): bl/blx to
     a symbol are calls; b/b.w to the start of another function are tail calls (counted like
     calls: conservative). Indirect calls (blx rN) and dynamic frames are reported; they would
     make the bound invalid, so the report fails if one is reachable.
  3. Worst path from each root = frame + the deepest callee, by depth-first search; a cycle
     (recursion) is reported and fails the report.
  4. For main, the interrupt on top: the deepest exception handler plus the hardware exception
     frame with the lazily stacked FPU context (26 words = 104 bytes, +4 for alignment).
"""
import argparse
import glob
import os
import re
import subprocess
import sys


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def read_su(su_dir):
    """name -> (bytes, qualifier, file); names of clones as the compiler writes them."""
    frames = {}
    for path in sorted(glob.glob(os.path.join(su_dir, "**", "*.su"), recursive=True)):
        with open(path) as f:
            for line in f:
                parts = line.rstrip("\n").split("\t")
                if len(parts) < 3:
                    continue
                loc, size, qual = parts[0], int(parts[1]), parts[2]
                name = loc.rsplit(":", 1)[-1]
                src = loc.split(":", 1)[0]
                old = frames.get(name)
                if old is None or size > old[0]:
                    frames[name] = (size, qual, src)
    return frames


FUNC_RE = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")
INSN_RE = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")
TARGET_RE = re.compile(r"\b([0-9a-f]+) <([^>+]+)(\+0x[0-9a-f]+)?>")
REGLIST_RE = re.compile(r"\{([^}]*)\}")


def count_regs(reglist):
    n = 0
    for item in reglist.split(","):
        item = item.strip()
        if not item:
            continue
        m = re.match(r"^([a-z]+)(\d+)-[a-z]+(\d+)$", item)
        if m:
            n += int(m.group(3)) - int(m.group(2)) + 1
        else:
            n += 1
    return n


def parse_objdump(text):
    """Functions: name -> dict(addr, insns=[(mnemonic, operands)])."""
    funcs = {}
    cur = None
    for line in text.splitlines():
        m = FUNC_RE.match(line)
        if m:
            cur = m.group(2)
            funcs[cur] = {"addr": int(m.group(1), 16), "insns": []}
            continue
        if cur is None:
            continue
        m = INSN_RE.match(line)
        if m:
            funcs[cur]["insns"].append((m.group(2), m.group(3)))
    return funcs


def prologue_frame(insns):
    """Largest amount the function takes from sp, and whether sp is moved by a register (dynamic).

    The whole body is scanned in layout order, keeping the running total of what is pushed or
    subtracted (push, stmdb sp!, vpush, sub sp) minus what is given back (pop, ldmia sp!, vpop,
    add sp); the maximum is the frame. Scanning the body, not just the first instructions, covers
    gcc's shrink-wrapping (an early exit before the prologue)."""
    cur = 0
    most = 0
    dynamic = False
    for mnem, ops in insns:
        base = mnem.split(".")[0]
        regs = REGLIST_RE.search(ops)
        if base == "push" or (base == "stmdb" and ops.startswith("sp!")):
            cur += 4 * count_regs(regs.group(1))
        elif base == "vpush":
            cur += (8 if regs.group(1).strip().startswith("d") else 4) * count_regs(regs.group(1))
        elif base == "pop" or (base in ("ldmia", "ldm") and ops.startswith("sp!")):
            cur -= 4 * count_regs(regs.group(1))
        elif base == "vpop":
            cur -= (8 if regs.group(1).strip().startswith("d") else 4) * count_regs(regs.group(1))
        elif base in ("sub", "subw") and re.match(r"^sp,\s*(sp,\s*)?#", ops):
            cur += int(re.search(r"#(\d+)", ops).group(1))
        elif base in ("add", "addw") and re.match(r"^sp,\s*(sp,\s*)?#", ops):
            cur -= int(re.search(r"#(\d+)", ops).group(1))
        elif base in ("sub", "add", "mov") and re.match(r"^sp,\s*(sp,\s*)?r\d", ops):
            dynamic = dynamic or base == "sub"
        most = max(most, cur)
    return most, dynamic


def map_origin(path):
    if "libgcc.a" in path:
        return "libgcc (soft-float double: __aeabi_d*)"
    if "libm.a" in path:
        return "libm (double sqrt, trig, pow, in software)"
    if "libc" in path:
        return "libc-nano"
    if "/fsw/tables/" in path:
        return "braking table (fsw/tables)"
    if "/fsw/" in path:
        return "fsw code and constants"
    if "tools/arm" in path:
        return "start-up, main"
    return "other"


def map_breakdown(map_path):
    """Bytes of flash (.text, .rodata, vectors) and RAM (.data, .bss) by origin, from the map."""
    flash, ram = {}, {}
    started = False
    pending = None
    line_re = re.compile(r"^\s*(\.[^\s]+|COMMON)?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)$")
    with open(map_path) as f:
        for line in f:
            if not started:
                started = line.startswith("Linker script and memory map")
                continue
            m = line_re.match(line.rstrip("\n"))
            if not m:
                pending = line.split()[0] if line.startswith(" .") and len(line.split()) == 1 else pending
                continue
            name = m.group(1) or pending
            pending = None
            size = int(m.group(3), 16)
            if size == 0 or name is None or not (m.group(4).endswith(".o") or ".a(" in m.group(4)):
                continue
            origin = map_origin(m.group(4))
            if name.startswith((".text", ".rodata", ".isr_vector")):
                flash[origin] = flash.get(origin, 0) + size
            elif name.startswith((".data", ".bss", "COMMON")):
                ram[origin] = ram.get(origin, 0) + size
    return flash, ram


def su_lookup(su, name):
    """The .su entry of an ELF symbol (clones: 'f.part.0' in the ELF may be 'f.part' in .su)."""
    if name in su:
        return su[name]
    stripped = re.sub(r"\.\d+$", "", name)
    return su.get(stripped)


def call_graph(funcs):
    starts = {f["addr"]: name for name, f in funcs.items()}
    edges = {}
    indirect = {}
    for name, f in funcs.items():
        out = set()
        for mnem, ops in f["insns"]:
            base = mnem.split(".")[0]
            if base in ("bl", "blx"):
                m = TARGET_RE.search(ops)
                if m:
                    out.add(m.group(2))
                elif base == "blx":
                    indirect.setdefault(name, []).append(ops)
            elif base == "b" or re.match(r"^b(eq|ne|cs|cc|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)$", base):
                m = TARGET_RE.search(ops)
                if m and m.group(3) is None and m.group(2) != name and int(m.group(1), 16) in starts:
                    out.add(m.group(2))  # tail call
            elif base == "bx" and not ops.startswith("lr"):
                indirect.setdefault(name, []).append(mnem + " " + ops)
        edges[name] = sorted(out)
    return edges, indirect


def worst_path(root, edges, frame, problems):
    memo = {}
    on_stack = set()

    def visit(fn):
        if fn in memo:
            return memo[fn]
        if fn in on_stack:
            problems.append(f"recursion through {fn}")
            return (0, [])
        on_stack.add(fn)
        best = (0, [])
        for callee in edges.get(fn, []):
            c = visit(callee)
            if c[0] > best[0]:
                best = c
        on_stack.discard(fn)
        res = (frame(fn) + best[0], [fn] + best[1])
        memo[fn] = res
        return res

    return visit(root), memo


def reachable(root, edges):
    seen, todo = set(), [root]
    while todo:
        f = todo.pop()
        if f not in seen:
            seen.add(f)
            todo.extend(edges.get(f, []))
    return seen


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--su-dir", required=True)
    ap.add_argument("--root", action="append", required=True, help="function whose worst stack path is wanted")
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--size", default="arm-none-eabi-size")
    ap.add_argument("--text-max", type=int, required=True, help="bytes allowed for .text (flash)")
    ap.add_argument("--ram-max", type=int, required=True, help="bytes allowed for .data + .bss")
    ap.add_argument("--text-goal", type=int, help="the .text the image should reach (reported, not enforced: "
                    "the distance to it is printed; --text-max is the limit that fails)")
    ap.add_argument("--isr", action="append", default=["SysTick_Handler"], help="interrupt handlers in use")
    ap.add_argument("--map", help="the linker map (for the size by origin)")
    args = ap.parse_args()
    fail = False

    # ---- size
    berkeley = run([args.size, "-B", args.elf]).splitlines()[1].split()
    text, data, bss = int(berkeley[0]), int(berkeley[1]), int(berkeley[2])
    print(f"arm: {args.elf}: Cortex-M4F (thumb, fpv4-sp-d16 hard-float ABI, newlib-nano)")
    print(f"arm: size  .text {text} B ({text / 1024:.1f} KiB; code + read-only data, limit <= {args.text_max // 1024} KiB)")
    if args.text_goal is not None:
        over = text - args.text_goal
        print(f"arm: size  .text against the goal of {args.text_goal // 1024} KiB ({args.text_goal} B): "
              + (f"{over} B ({over / 1024:.1f} KiB) above it" if over > 0 else f"met, {-over} B to spare"))
    print(f"arm: size  .data {data} B + .bss {bss} B = {data + bss} B ({(data + bss) / 1024:.2f} KiB, limit <= {args.ram_max // 1024} KiB)")
    if text > args.text_max:
        print("arm: FAILED: .text above its target")
        fail = True
    if data + bss > args.ram_max:
        print("arm: FAILED: .data + .bss above their target")
        fail = True

    # ---- where the bytes come from (the linker map: every input section placed, by its file)
    if args.map:
        flash, ram = map_breakdown(args.map)
        print("arm: flash by origin: " + ", ".join(f"{k} {v} B" for k, v in sorted(flash.items(), key=lambda x: -x[1])))
        print("arm: ram by origin:   " + ", ".join(f"{k} {v} B" for k, v in sorted(ram.items(), key=lambda x: -x[1])))

    # ---- stack
    su = read_su(args.su_dir)
    funcs = parse_objdump(run([args.objdump, "-d", "--no-show-raw-insn", args.elf]))
    edges, indirect = call_graph(funcs)
    agree = disagree = 0
    mism = []
    dynamic = set()
    for name, f in funcs.items():
        est, dyn = prologue_frame(f["insns"])
        if dyn:
            dynamic.add(name)
        s = su_lookup(su, name)
        if s is not None:
            if s[0] == est:
                agree += 1
            else:
                disagree += 1
                mism.append(f"{name} (.su {s[0]}, prologue {est})")
    print(f"arm: stack frames: {len(su)} from -fstack-usage (.su), the others from the disassembly; "
          f"the prologue reading agrees with .su on {agree} of {agree + disagree} functions"
          + (f" (differs: {', '.join(mism[:6])})" if mism else ""))
    not_static = [f"{n} ({q})" for n, (sz, q, src) in su.items() if q != "static"]
    if not_static:
        print("arm: functions with a non-static frame (.su): " + ", ".join(not_static))

    def frame(fn):
        s = su_lookup(su, fn)
        if s is not None:
            return s[0]
        if fn in funcs:
            return prologue_frame(funcs[fn]["insns"])[0]
        return 0

    fsw_funcs = set()
    for path in glob.glob(os.path.join(args.su_dir, "fsw", "**", "*.su"), recursive=True):
        with open(path) as f:
            for line in f:
                fsw_funcs.add(line.split("\t")[0].rsplit(":", 1)[-1])
    calls = {}
    for name, f in funcs.items():
        if name in fsw_funcs or re.sub(r"\.\d+$", "", name) in fsw_funcs:
            for mnem, ops in f["insns"]:
                m = TARGET_RE.search(ops)
                if mnem.split(".")[0] in ("bl", "b") and m and re.match(r"__aeabi_[dl]|__(add|sub|mul|div)df3", m.group(2)):
                    calls[m.group(2)] = calls.get(m.group(2), 0) + 1
    print(f"arm: fsw code makes {sum(calls.values())} calls (call sites) to software double routines: "
          + ", ".join(f"{k} {v}" for k, v in sorted(calls.items(), key=lambda x: -x[1])[:8]))

    results = {}
    for root in args.root:
        if root not in funcs:
            print(f"arm: FAILED: root {root} is not in the image")
            fail = True
            continue
        problems = []
        (depth, path), _ = worst_path(root, edges, frame, problems)
        reach = reachable(root, edges)
        for fn in sorted(reach):
            if fn in indirect:
                problems.append(f"indirect branch in {fn}: {indirect[fn][0]}")
            if fn in dynamic:
                problems.append(f"dynamic stack frame in {fn}")
            s = su_lookup(su, fn)
            if s is not None and s[1] != "static":
                problems.append(f"{fn}: frame {s[1]}")
        results[root] = depth
        chain = " -> ".join(f"{fn}({frame(fn)})" for fn in path)
        print(f"arm: worst stack from {root}: {depth} B over {len(reach)} reachable functions; deepest path: {chain}")
        for p in sorted(set(problems)):
            print(f"arm: FAILED: {p} (the bound does not hold)")
            fail = True

    if "main" in results:
        isr = max((worst_path(h, edges, frame, [])[0][0] for h in args.isr if h in funcs), default=0)
        exc = 104 + 4  # 8 basic + 18 FPU words (lazy FP stacking) + alignment padding
        total = results["main"] + isr + exc
        reserve = None
        for l in run([args.objdump.replace("objdump", "nm"), args.elf]).splitlines():
            p = l.split()
            if len(p) == 3 and p[2] == "_stack_reserve":
                reserve = int(p[0], 16)
        print(f"arm: worst stack of the image: main {results['main']} B + interrupt ({', '.join(args.isr)}) {isr} B "
              f"+ exception frame with FPU context {exc} B = {total} B"
              + (f"; linker reserve {reserve} B (margin {reserve - total} B)" if reserve else ""))
        if reserve is not None and total > reserve:
            print("arm: FAILED: the worst-case stack exceeds the linker script's reserve")
            fail = True
    print("arm: FAILED" if fail else "arm: ok")
    return 1 if fail else 0


if __name__ == "__main__":
    sys.exit(main())
