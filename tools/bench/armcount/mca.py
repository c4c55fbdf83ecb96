"""llvm-mca-14 cycle estimates for armcount.py --mca (an estimate, never a measurement).

The plugin (profile=on) reports every translated block (address, bytes) and, per marker segment,
how often each block ran. Each block that ran is disassembled (llvm-mc-14) and handed to llvm-mca-14
as its own code region; llvm-mca's steady-state cycles per iteration of the block, times the block's
executed count, summed, estimate the cycles of an op, of push_frame and of infer. Inner loops are
blocks (a loop body is one block), so this is llvm-mca on each kernel's inner loop weighted by its
exact iteration count, plus the same for the straight-line code around it. What it ignores: cache
misses and memory bandwidth (llvm-mca assumes L1 hits), branch mispredictions, and overlap between
different blocks. LLVM 14 has a Cortex-A55 model; it schedules cortex-a76 / cortex-a78 /
neoverse-n1 with its Cortex-A57 model (3-wide), the closest it has to an A78-class core.
"""
import os
import re
import subprocess

# (-mcpu, label, GHz): the core and clock each estimate is quoted for.
CORES = [
    ("cortex-a55", "Cortex-A55 little core (LLVM 14 Cortex-A55 model)", 1.8),
    ("cortex-a78", "Cortex-A78-class big core (LLVM 14 models it with its Cortex-A57 model)", 2.4),
]
SEPARATOR = "hint\t#127"  # HINT #127 (0xd5032fff) between blocks in the disassembler's input
ATTRS = "+dotprod,+i8mm,+fullfp16"


def disassemble(blocks, ids, work, name):
    """{block id: [instruction text]} and the number of words llvm-mc could not decode."""
    words = []
    for i in ids:
        b = bytes.fromhex(blocks[i]["bytes"])
        words += [" ".join(f"0x{x:02x}" for x in b[k:k + 4]) for k in range(0, len(b), 4)]
        words.append("0xff 0x2f 0x03 0xd5")
    src = os.path.join(work, f"{name}.blocks.txt")
    with open(src, "w") as f:
        f.write("\n".join(words) + "\n")
    r = subprocess.run(["llvm-mc-14", "--disassemble", "-triple=aarch64", f"-mattr={ATTRS}", src],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, check=True)
    undecoded = r.stderr.count("invalid instruction encoding")
    out, current = {}, []
    it = iter(ids)
    for line in r.stdout.splitlines():
        line = line.strip()
        if not line or line.startswith("."):
            continue
        if line.replace(" ", "\t") == SEPARATOR or line == "hint #127":
            out[next(it)] = current
            current = []
        else:
            current.append(line)
    return out, undecoded


def mca_cycles(asm, ids, mcpu, work, name):
    """{block id: cycles per iteration} from one llvm-mca run over every block as a region. An
    instruction llvm-mca rejects is dropped (and counted) and the run repeated."""
    lines = []
    for i in ids:
        lines.append(f"# LLVM-MCA-BEGIN b{i}")
        lines += asm[i]
        lines.append(f"# LLVM-MCA-END b{i}")
    dropped = 0
    path = os.path.join(work, f"{name}.{mcpu}.s")
    for _ in range(200):
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        r = subprocess.run(["llvm-mca-14", "-mtriple=aarch64", f"-mcpu={mcpu}", f"-mattr={ATTRS}", "-iterations=100",
                            "--resource-pressure=0", "--instruction-info=0", path],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if r.returncode == 0:
            break
        m = re.search(re.escape(path) + r":(\d+):", r.stderr)
        if m is None:
            raise SystemExit(f"armcount --mca: llvm-mca-14 failed:\n{r.stderr[:2000]}")
        del lines[int(m.group(1)) - 1]
        dropped += 1
    cycles, region = {}, None
    for line in r.stdout.splitlines():
        m = re.match(r"\[\d+\] Code Region - b(\d+)", line)
        if m:
            region = int(m.group(1))
        m = re.match(r"Iterations:\s+(\d+)", line)
        if m:
            iterations = int(m.group(1))
        m = re.match(r"Total Cycles:\s+(\d+)", line)
        if m and region is not None:
            cycles[region] = int(m.group(1)) / iterations
    return cycles, dropped


def estimate(blocks, seg_blocks, rows, work, name):
    counts = {}  # key -> {block: executions}
    for key, segment in seg_blocks:
        acc = counts.setdefault(key, {})
        for b, n in segment.items():
            acc[b] = acc.get(b, 0) + n
    ids = sorted({b for c in counts.values() for b in c if b in blocks})
    asm, undecoded = disassemble(blocks, ids, work, name)
    ids = [i for i in ids if asm.get(i)]
    result = {"method": __doc__.strip().split("\n\n")[0].replace("\n", " "), "undecoded_words": undecoded,
              "cores": []}
    by_key = {(r["plan"], r["index"]): r for r in rows}
    for mcpu, label, ghz in CORES:
        cpi, dropped = mca_cycles(asm, ids, mcpu, work, name)
        phase_cycles = {"push_frame": 0.0, "infer": 0.0}
        for key, c in counts.items():
            cycles = sum(n * cpi.get(b, 0.0) for b, n in c.items())
            phase = key[1] if key[0] == "glue" else ("push_frame" if key[0] == "frame" else "infer")
            phase_cycles[phase] += cycles
            if key in by_key:
                row = by_key[key]
                row.setdefault("estimate_cycles", {})[mcpu] = round(cycles)
                # The inner loop: the block with the most executed instructions.
                hot = max(c, key=lambda b: c[b] * blocks[b]["insns"])
                loop = row.setdefault("inner_loop", {"symbol": blocks[hot]["symbol"],
                                                     "vaddr": hex(blocks[hot]["vaddr"]),
                                                     "insns": blocks[hot]["insns"], "iterations": c[hot],
                                                     "cycles_per_iteration": {}})
                loop["cycles_per_iteration"][mcpu] = cpi.get(hot)
        ms = {p: v / (ghz * 1e6) for p, v in phase_cycles.items()}
        result["cores"].append({"mcpu": mcpu, "label": label, "ghz": ghz, "dropped_instructions": dropped,
                                "push_frame_cycles": round(phase_cycles["push_frame"]),
                                "infer_cycles": round(phase_cycles["infer"]),
                                "push_frame_ms": ms["push_frame"], "infer_ms": ms["infer"],
                                "frame_ms": ms["push_frame"] + ms["infer"], "is_estimate": True})
    return result
