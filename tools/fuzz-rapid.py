#!/usr/bin/env python3
"""Fuzzes the RAPID writer from the outside: writes modules for path files and folders with
hostile names (newlines, RAPID keywords, quotes, control and Unicode separator characters),
random speeds and run-ups, through `plan --rapid` and `cover --out-dir`, then checks that
every module passes `rapidchecker` and that no line outside a comment holds anything but
what the writer emits (no input can add a line of code).
Usage: tools/fuzz-rapid.py [CASES] (default 60); needs `pip install rapidchecker==0.1.5` in
target/pyenv (tools/check-rapid.sh makes it)."""
import os, random, re, shutil, subprocess, sys, tempfile

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
binary = os.path.join(root, "target/release/basepos")
python = os.path.join(root, "target/pyenv/bin/python")
cases = int(sys.argv[1]) if len(sys.argv) > 1 else 60
rng = random.Random(20261217)
pieces = ["\n", "\r", "\r\n", "ENDMODULE", "MODULE evil", "PROC main()", "ENDPROC", '"', "'",
          "\\", "!", ";", "\t", "\x1b[2J", "\x7f", "\u2028", "\u2029", "\u0085", "é", " ",
          "MoveL p0001, v1000, fine, tool0;", "$HOME", "`ls`", "*"]
paths = ["raster_strokes_along.csv", "scenario1_flat_1800.csv", "raster_strokes_travel.csv"]
code = re.compile(r"^\s*(!|MODULE |ENDMODULE$|PERS |CONST |VAR triggdata |PROC main\(\)$|"
                  r"ENDPROC$|MoveAbsJ |MoveJ |MoveL |TriggL |TriggIO )")

def hostile_name():
    name = "".join(rng.choice(pieces) for _ in range(rng.randint(1, 6)))
    return name.replace("/", "_").replace("\0", "_") + ".csv"

def check_lines(module, text):
    lines = text.split("\n")
    assert text.endswith("ENDMODULE\n"), module
    for line in lines[:-1]:
        if not code.match(line):
            raise SystemExit(f"{module}: a line the writer does not emit: {line!r}")
    for word in ("MODULE ", "PROC "):
        n = sum(1 for l in lines if l.lstrip().startswith(word))
        if n != 1:
            raise SystemExit(f"{module}: {n} lines start with {word!r}")

work = tempfile.mkdtemp(prefix="basepos-fuzz-rapid-")
modules = []
for k in range(cases):
    d = os.path.join(work, f"case{k:03}")
    os.makedirs(d)
    name = os.path.join(d, hostile_name())
    shutil.copy(os.path.join(root, "data/paths", rng.choice(paths)), name)
    speed = rng.choice(["50", "500", "1234.5", "3000"])
    run_up = rng.choice(["0", "0", "50", "250.5"])
    spray = rng.choice(["fixed", "symmetric"])
    common = [name, "--speed", speed, "--run-up", run_up, "--spray", spray]
    if k % 3 == 2:
        out = os.path.join(d, hostile_name()[:-4])
        subprocess.run([binary, "cover", *common, "--out-dir", out, "--rapid-tool-load", "6.5,0,0,100"], capture_output=True)
        found = [os.path.join(out, f) for f in os.listdir(out) if f.endswith(".mod")] if os.path.isdir(out) else []
    else:
        mod = os.path.join(d, "p.mod")
        r = subprocess.run([binary, "plan", *common, "--no-map", "--rapid", mod, "--rapid-tool-load", "6.5"], capture_output=True)
        if r.returncode != 0:
            raise SystemExit(f"plan failed: {r.stderr.decode(errors='replace')}")
        found = [mod] if os.path.exists(mod) else []
    for m in found:
        check_lines(m, open(m, encoding="utf-8").read())
    modules += found
r = subprocess.run([python, "-m", "rapidchecker", *modules], capture_output=True, text=True)
if r.returncode != 0:
    raise SystemExit(f"rapidchecker: {r.stdout}{r.stderr}")
shutil.rmtree(work)
print(f"fuzz-rapid: {cases} cases, {len(modules)} modules, every one passes rapidchecker; "
      "no line outside a comment that the writer does not emit")
