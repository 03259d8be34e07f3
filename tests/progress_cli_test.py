"""The CLI's progress bars never move back (issue 22): hedge sweep under a pseudo-terminal.

The bar is drawn only on a terminal, so stderr is the slave side of a pty and this test reads
every frame from the master. The sweep's bisection of its jump adds plans after the grid, so its
total grows: the bar must keep its filled part and say that the total changed.
"""
import os
import pty
import re
import subprocess
import sys
import tempfile

hedge, scenarios = sys.argv[1], sys.argv[2]
master, slave = pty.openpty()
# Thousands of grid points: the run lasts past the bar's first second even on a quick machine.
# stdout to a file: a pipe nobody reads while the terminal is drained would fill and block.
out = tempfile.TemporaryFile()
proc = subprocess.Popen(
    [hedge, "sweep", os.path.join(scenarios, "thesis_exp1.yaml"), "--robot", "r2",
     "--survival", "0:1:8001", "--json"],
    stdout=out, stderr=slave, stdin=subprocess.DEVNULL)
os.close(slave)
chunks = []
while True:
    try:
        data = os.read(master, 65536)
    except OSError:  # EIO: the child closed the terminal
        break
    if not data:
        break
    chunks.append(data)
status = proc.wait()
out.seek(0)
stdout = out.read()
text = b"".join(chunks).decode("utf-8", "replace")

def fail(message):
    print(f"progress_cli_test: {message}\n--- terminal ---\n{text[-3000:]}", file=sys.stderr)
    sys.exit(1)

if status != 0:
    fail(f"hedge sweep exited {status}")
if b'"jumps"' not in stdout:
    fail("no JSON on stdout")
# One line per stage: the grid's, then the bisections' once they raise the total.
pattern = r"sweeping \[([#.]+)\]\s+(\d+)%\s+(\d+)/(\d+)( more)? plans([^\r\n\x1b]*)"
lines = [re.findall(pattern, line) for line in text.split("\n")]
lines = [frames for frames in lines if frames]
if len(lines) != 2:
    fail(f"{len(lines)} bar lines; expected the grid's and, below it, the bisections'")
for number, frames in enumerate(lines):
    percents = [int(f[1]) for f in frames]
    filled = [f[0].count("#") for f in frames]
    for i in range(1, len(frames)):
        if percents[i] < percents[i - 1] or filled[i] < filled[i - 1]:
            fail(f"line {number}, frame {i} went back: {percents[i - 1]}% -> {percents[i]}%")
    if percents[-1] != 100:
        fail(f"line {number} ends at {percents[-1]}%, not 100%")
    if filled.count(30) != 1:
        fail(f"line {number} draws its full bar {filled.count(30)} times")
grid, bisections = lines
if any(f[4] or int(f[3]) != 8001 for f in grid):
    fail("the grid's line counts something other than its 8001 plans")
if grid[-1][2] != "8001":
    fail(f"the grid's line ends at {grid[-1][2]}/8001")
for f in bisections:
    if not f[4] or "total now" not in f[5] or "was 8001" not in f[5]:
        fail(f"a bisection frame does not say the total grew: {f}")
print(f"progress_cli_test: grid {len(grid)} frames, bisections {len(bisections)} frames "
      f"({bisections[-1][3]} more plans), both monotone to 100%")
