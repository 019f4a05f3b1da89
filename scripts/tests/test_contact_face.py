import os
import tempfile
import unittest

from rubberfric_tools import contact_face


def write_face(d, nx, nz, indicator):
    path = os.path.join(d, "contact_face.csv")
    with open(path, "w") as fh:
        fh.write("i,j,x [mm],y [mm],z [mm],gap [mm],pressure [MPa],indicator,weight\n")
        for j in range(nz):
            for i in range(nx):
                phi = indicator(i, j)
                fh.write(f"{i},{j},{i},0,{j},{-phi},{max(phi, 0.0)},{phi},1\n")
    return path


class ContactFace(unittest.TestCase):
    def test_patches_join_across_the_periodic_seams(self):
        # Contact on the corners of an 8×8 grid (one patch across both seams) and a 2×2 block
        # in the middle; one open region around them.
        corner = lambda i, j: (i in (0, 7)) and (j in (0, 7))
        middle = lambda i, j: i in (3, 4) and j in (3, 4)
        with tempfile.TemporaryDirectory() as d:
            face = contact_face.read_face(
                write_face(d, 8, 8, lambda i, j: 1.0 if corner(i, j) or middle(i, j) else -1.0))
        inside = lambda k: face["indicator"][k] > 0
        self.assertEqual(contact_face.connected_regions(face, inside), [4, 4])
        self.assertEqual(contact_face.connected_regions(face, lambda k: not inside(k)), [56])
        self.assertAlmostEqual(face.share(inside), 8 / 64)
        self.assertAlmostEqual(face.mean("pressure"), 8 / 64)
        self.assertAlmostEqual(face.mean("gap", where=inside), -1.0)

    def test_diagonal_neighbours_do_not_connect(self):
        with tempfile.TemporaryDirectory() as d:
            face = contact_face.read_face(
                write_face(d, 4, 4, lambda i, j: 1.0 if (i, j) in ((0, 0), (1, 1)) else -1.0))
        self.assertEqual(contact_face.connected_regions(face, lambda k: face["indicator"][k] > 0), [1, 1])

    def test_a_malformed_file_is_named(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "contact_face.csv")
            with open(path, "w") as fh:
                fh.write("i,j,gap\n0,0,1\n")
            with self.assertRaisesRegex(ValueError, "contact_face.csv: no column 'pressure'"):
                contact_face.read_face(path)


if __name__ == "__main__":
    unittest.main()
