"""The README against the program: its default-scene block is what `rubberfric scene --default`
prints, the annotated default scene of docs/scenes.md resolves to the same scene, its links
lead to files, and its quick start runs as written (from the repository's root, like a
newcomer; an existing `out/` is moved aside for the run and put back afterwards).

The checks that need the binary skip, saying so, when it is not built (`scripts/test` builds
it first)."""

import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

from rubberfric_tools import runner

ROOT = runner.ROOT
README = ROOT / "README.md"
DOCS = ROOT / "docs"

# Pages that the README's reorganization moved its reference material to; each is linked once.
REFERENCE_PAGES = ["docs/usage.md", "docs/scenes.md", "docs/outputs.md", "docs/solvers.md",
                   "docs/mpi.md", "docs/python.md", "docs/accuracy.md", "docs/verification.md"]


def marked_block(text: str, marker: str) -> str:
    """The fenced code block that follows the HTML comment ``<!-- marker…-->``."""
    at = text.find(f"<!-- {marker}")
    if at < 0:
        raise AssertionError(f"no <!-- {marker} --> marker")
    m = re.compile(r"```[a-z]*\n(.*?)```\n", re.S).search(text, at)
    if not m:
        raise AssertionError(f"no fenced block after <!-- {marker} -->")
    return m.group(1)


def binary_or_skip(test: unittest.TestCase) -> str:
    exe = runner.rubberfric_binary()
    if not os.path.isfile(exe):
        test.skipTest(f"the rubberfric binary is not built ({exe}; build it with "
                      "`cargo build --release` or scripts/setup)")
    return exe


def run_binary(exe: str, *args: str) -> str:
    done = subprocess.run([exe, *args], capture_output=True, text=True, env=runner.run_env())
    if done.returncode != 0:
        raise AssertionError(f"{exe} {' '.join(args)} failed: {done.stderr}")
    return done.stdout


class Structure(unittest.TestCase):
    def setUp(self):
        self.text = README.read_text()
        self.lines = self.text.splitlines()

    def test_length_and_sections(self):
        self.assertLessEqual(len(self.lines), 250)
        heads = [i for i, ln in enumerate(self.lines) if ln.startswith("## ")]
        self.assertEqual(self.lines[heads[0]], "## Quick start")
        self.assertLessEqual(heads[1] - heads[0], 40, "the quick start is at most 40 lines")
        self.assertIn("## Two commands", [self.lines[i] for i in heads])
        # The Layout section is the last one.
        self.assertEqual(self.lines[heads[-1]], "## Layout")

    def test_two_commands(self):
        block = self.text[self.text.index("## Two commands"):]
        block = marked_or_first_block(block)
        self.assertRegex(block, r"(?m)^scripts/run\s")
        self.assertRegex(block, r"(?m)^scripts/test\s")

    def test_links_lead_to_files(self):
        for page in [README, *[ROOT / p for p in REFERENCE_PAGES], ROOT / "python" / "README.md",
                     DOCS / "friction-table" / "README.md"]:
            if not page.exists():
                self.fail(f"{page.relative_to(ROOT)} does not exist")
            for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", page.read_text()):
                if re.match(r"^[a-z]+://", target):
                    continue
                with self.subTest(page=page.name, link=target):
                    self.assertTrue((page.parent / target).exists(),
                                    f"{page.relative_to(ROOT)} links to {target}, which does not exist")

    def test_reference_pages_linked_once(self):
        links = re.findall(r"\]\(([^)#]+)", self.text)
        for page in REFERENCE_PAGES:
            with self.subTest(page=page):
                self.assertEqual(links.count(page), 1, f"the README links {page} {links.count(page)} times")


def marked_or_first_block(text: str) -> str:
    m = re.search(r"```[a-z]*\n(.*?)```\n", text, re.S)
    return m.group(1) if m else ""


class DefaultScene(unittest.TestCase):
    def test_readme_block_is_the_embedded_default_scene(self):
        exe = binary_or_skip(self)
        printed = run_binary(exe, "scene", "--default")
        block = marked_block(README.read_text(), "default-scene")
        self.assertEqual(block, printed, "the README's default-scene block differs from "
                         "`rubberfric scene --default`; regenerate it from the binary")

    def test_annotated_scene_resolves_like_the_default(self):
        exe = binary_or_skip(self)
        annotated = marked_block((DOCS / "scenes.md").read_text(), "annotated-default-scene")
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "annotated.toml")
            with open(path, "w") as fh:
                fh.write(annotated)
            got = json.loads(run_binary(exe, "scene", "--resolve", path))
        want = json.loads(run_binary(exe, "scene", "--resolve"))
        self.assertEqual(got["scene"], want["scene"])
        self.assertEqual(got["derived"], want["derived"])


class QuickStart(unittest.TestCase):
    """Runs the README's quick-start block with bash from the repository's root."""

    def setUp(self):
        exe = ROOT / "target" / "release" / "rubberfric"  # what the quick start's commands run
        if not exe.is_file():
            self.skipTest(f"the rubberfric binary is not built ({exe}; scripts/setup builds it)")
        self.out = ROOT / "out"
        self.saved = None
        if self.out.exists():
            self.saved = Path(tempfile.mkdtemp(prefix="quickstart-saved-", dir=ROOT / "target"))
            os.rename(self.out, self.saved / "out")

    def tearDown(self):
        shutil.rmtree(self.out, ignore_errors=True)
        if self.saved is not None:
            os.rename(self.saved / "out", self.out)
            self.saved.rmdir()

    def test_quick_start_runs_as_written(self):
        block = marked_block(README.read_text(), "quickstart")
        start = time.monotonic()
        done = subprocess.run(["bash", "-euo", "pipefail", "-c", block], cwd=ROOT, capture_output=True,
                              text=True, env=runner.run_env(), timeout=900)
        elapsed = time.monotonic() - start
        print(f"\nquick start: {elapsed:.0f} s", file=sys.stderr)
        self.assertEqual(done.returncode, 0, f"the quick start failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
        with open(self.out / "result.json") as fh:
            result = json.load(fh)
        mu = result["mu"]["mean"]
        self.assertTrue(math.isfinite(mu) and mu > 0)
        # The run's last line names μ, and the one-liner prints the same number.
        self.assertRegex(done.stdout, rf"(?m)^mu = {mu:.6f} ")
        self.assertIn(repr(mu), done.stdout.split())
        self.assertTrue((self.out / "mu.svg").is_file())
        # The PNG the quick start points at, beside every SVG.
        for png in (self.out / "mu.png", self.out / "sweep" / "mu_vs_velocity.png",
                    self.out / "sweep" / "mu_vs_pressure.png"):
            self.assertEqual(png.read_bytes()[:8], b"\x89PNG\r\n\x1a\n", png)
        for plot in ("mu_vs_velocity.svg", "mu_vs_pressure.svg"):
            self.assertTrue((self.out / "sweep" / plot).is_file(), plot)
        lines = (self.out / "sweep" / "table" / "friction_table.csv").read_text().splitlines()
        self.assertEqual(lines[0], "pressure [MPa],velocity [mm/s],mu_mean,mu_steady,mu_uncertainty")
        grid = {(float(r.split(",")[0]), float(r.split(",")[1])) for r in lines[1:]}
        self.assertEqual(grid, {(p, v) for p in (0.5, 1.0) for v in (1.6, 16.0, 160.0)})
        # `cat` printed the table.
        self.assertIn(lines[-1], done.stdout)


if __name__ == "__main__":
    unittest.main()
