"""Readers of result.json, the CSV files and friction tables, on the repository's committed
example (docs/friction-table/) and on small files written here."""

import csv
import json
import math
import unittest
from unittest import mock

import rubberfric
from rubberfric import readers

from support import FRICTION_TABLE_DOCS, TempDir


class Csv(TempDir):
    def test_values_units_and_fallback(self):
        path = self.tmp / "timeseries.csv"
        path.write_text("t [s],mu,F_N [MPa*mm],newton_iterations,phase\n"
                        "0.000000000000e0,NaN,1e-1,3,pressure\n1.5e-3,0.25,2,4,sliding\n")
        rows = rubberfric.read_timeseries(self.tmp, as_frame=False)
        self.assertEqual(list(rows[0]), ["t", "mu", "F_N", "newton_iterations", "phase"])
        self.assertTrue(math.isnan(rows[0]["mu"]))
        self.assertEqual((rows[1]["t"], rows[1]["F_N"], rows[1]["phase"]), (1.5e-3, 2.0, "sliding"))
        self.assertIsInstance(rows[1]["F_N"], float)  # a float column throughout
        self.assertIsInstance(rows[1]["newton_iterations"], int)
        self.assertEqual(rubberfric.column_units(path), {"t": "s", "F_N": "MPa*mm"})
        # Without pandas the default is the list of dicts.
        with mock.patch.object(readers, "have_pandas", return_value=False):
            plain = rubberfric.read_timeseries(path)
        self.assertIsInstance(plain, list)
        self.assertEqual(plain[1], rows[1])

    @unittest.skipUnless(readers.have_pandas(), "pandas is not installed (Debian: python3-pandas)")
    def test_frame(self):
        path = self.tmp / "sweep.csv"
        path.write_text("pressure,velocity,mu_mean\n0.5,1,0.1\n0.5,10,0.2\n")
        df = rubberfric.read_sweep(path)
        self.assertEqual(list(df.columns), ["pressure", "velocity", "mu_mean"])
        self.assertEqual(df["mu_mean"].tolist(), [0.1, 0.2])

    def test_empty_cells_and_a_table_with_units(self):
        # A steady sweep's table: axes with units, the uncertainty unknown (empty cells).
        path = self.tmp / "friction_table.csv"
        path.write_text("pressure [MPa],velocity [mm/s],mu_mean,mu_steady,mu_uncertainty\n"
                        "0.5,1,0.1,0.1,\n0.5,10,0.2,0.2,\n")
        rows = rubberfric.read_csv(path, as_frame=False)
        self.assertTrue(math.isnan(rows[0]["mu_uncertainty"]))
        t = rubberfric.read_friction_table(path)
        self.assertEqual((t.pressures, t.velocities), ([0.5], [1.0, 10.0]))
        self.assertEqual(t.mu(0.5, 10.0), 0.2)
        self.assertTrue(math.isnan(t.value("uncertainty", 0, 0)))
        self.assertEqual(rubberfric.column_units(path), {"pressure": "MPa", "velocity": "mm/s"})

    def test_malformed(self):
        (self.tmp / "sweep.csv").write_text("a,b\n1,2,3\n")
        with self.assertRaises(ValueError) as e:
            rubberfric.read_sweep(self.tmp)
        self.assertIn(":2:", str(e.exception))
        (self.tmp / "empty.csv").write_text("")
        with self.assertRaises(ValueError):
            rubberfric.read_csv(self.tmp / "empty.csv")

    def test_result(self):
        (self.tmp / "result.json").write_text(json.dumps({"mu": {"mean": 0.06, "periods": [0.05, 0.06]}}))
        r = rubberfric.read_result(self.tmp)
        self.assertEqual(rubberfric.lookup(r, "mu.mean"), 0.06)
        self.assertEqual(rubberfric.lookup(r, "mu.periods"), [0.05, 0.06])
        self.assertIsNone(rubberfric.lookup(r, "mu.max"))
        self.assertEqual(rubberfric.lookup(r, "mu.mean.x", "none"), "none")


class CommittedSweep(unittest.TestCase):
    """docs/friction-table/: a 3 × 5 sweep and the table `rubberfric table` made of it."""

    def test_sweep_csv(self):
        rows = rubberfric.read_sweep(FRICTION_TABLE_DOCS / "sweep", as_frame=False)
        self.assertEqual(len(rows), 15)
        self.assertEqual(sorted({r["pressure"] for r in rows}), [0.25, 0.5, 1.0])
        self.assertTrue(all(r["steady"] in (0, 1) for r in rows))

    def test_table_against_its_csv_and_the_moose_layout(self):
        t = rubberfric.read_friction_table(FRICTION_TABLE_DOCS)  # finds table/friction_table.csv
        self.assertEqual(t.pressures, [0.25, 0.5, 1.0])
        self.assertEqual(len(t.velocities), 5)
        with open(FRICTION_TABLE_DOCS / "table" / "friction_table.csv", newline="") as fh:
            for row in csv.DictReader(fh):
                r = {readers.column_name(k): v for k, v in row.items()}  # "pressure [MPa]"
                i, j = t.pressures.index(float(r["pressure"])), t.velocities.index(float(r["velocity"]))
                self.assertEqual(t.value("steady", i, j), float(r["mu_steady"]))
                self.assertEqual(t.value("mean", i, j), float(r["mu_mean"]))
                self.assertEqual(t.mu(float(r["pressure"]), float(r["velocity"])), float(r["mu_steady"]))
        # MOOSE's layout: the first line the velocities, then one line per pressure.
        lines = (FRICTION_TABLE_DOCS / "table" / "moose_mu_steady.csv").read_text().split()
        self.assertEqual([float(x) for x in lines[0].split(",")], t.velocities)
        for i, line in enumerate(lines[1:]):
            values = [float(x) for x in line.split(",")]
            self.assertEqual(values[0], t.pressures[i])
            self.assertEqual(values[1:], [t.value("steady", i, j) for j in range(5)])
        self.assertEqual(len(t.rows()), 15)

    def test_interpolation(self):
        t = rubberfric.read_friction_table(FRICTION_TABLE_DOCS / "table" / "friction_table.csv")
        p0, p1 = t.pressures[0], t.pressures[1]
        v0, v1 = t.velocities[1], t.velocities[2]
        # The midpoint in ln v is the geometric mean velocity.
        vm = math.sqrt(v0 * v1)
        self.assertAlmostEqual(t.mu(p0, vm), 0.5 * (t.value("steady", 0, 1) + t.value("steady", 0, 2)), places=15)
        pm = 0.5 * (p0 + p1)
        want = 0.25 * (t.value("steady", 0, 1) + t.value("steady", 0, 2) + t.value("steady", 1, 1) + t.value("steady", 1, 2))
        self.assertAlmostEqual(t.mu(pm, vm), want, places=15)
        # Held constant beyond the grid.
        self.assertEqual(t.mu(0.0, 1e-9), t.value("steady", 0, 0))
        self.assertEqual(t.mu(10.0, 1e9), t.value("steady", 2, 4))
        self.assertEqual(t.mu(10.0, v0, "mean"), t.value("mean", 2, 1))

    def test_incomplete_table_is_refused(self):
        with self.assertRaises(ValueError):
            readers.FrictionTable.read(FRICTION_TABLE_DOCS / "sweep" / "sweep.csv")  # other columns

    @unittest.skipUnless(readers.have_pandas(), "pandas is not installed (Debian: python3-pandas)")
    def test_table_frame(self):
        df = rubberfric.read_friction_table(FRICTION_TABLE_DOCS).to_frame()
        self.assertEqual(df.shape, (15, 5))


if __name__ == "__main__":
    unittest.main()
