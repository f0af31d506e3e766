#!/usr/bin/python3
"""rostest checker (see lcd_covisibility.test) of scripts/sim_covisibility.py.

The PNG reader against images written here with each of PNG's five filters; the overlap of two
cameras that look at a flat wall 2 m ahead (z forward, as splam_sim_record's optical frame): one
moved sideways by a known distance sees the share of the other's wall worked out by hand; a wall
point hidden behind a nearer object in the other view does not count; one facing away sees none."""
import os
import struct
import sys
import unittest
import zlib

import numpy as np
import rospkg
import rospy
import rostest

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("splam_mm"), "scripts"))
import sim_covisibility as cv  # noqa: E402

W, H, F = 64, 48, 32.0  # image size (px) and focal length (px): 90 deg horizontal field of view
CX, CY = (W - 1) / 2.0, (H - 1) / 2.0
CAMERA = (W, H, F, F, CX, CY, 1000.0)  # depth in mm


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def write_png16(path, img, kind):
    """16-bit grey PNG with every row filtered by `kind` (0-4), encoded here independently."""
    h, w = img.shape
    rows, prev = [], bytes(2 * w)
    for r in range(h):
        line = b"".join(struct.pack(">H", int(v)) for v in img[r])
        out = bytearray()
        for k, x in enumerate(line):
            a = line[k - 2] if k >= 2 else 0
            b = prev[k]
            c = prev[k - 2] if k >= 2 else 0
            pred = [0, a, b, (a + b) // 2, paeth(a, b, c)][kind]
            out.append((x - pred) & 0xFF)
        rows.append(bytes([kind]) + bytes(out))
        prev = line

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(b"".join(rows))) + chunk(b"IEND", b""))


def camera_at(x, yaw_deg=0.0):
    """Camera-to-world: optical frame (z forward) at (x, 0, 0), turned by yaw about the y axis."""
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    t = np.eye(4)
    t[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    t[0, 3] = x
    return t


class Covisibility(unittest.TestCase):
    def setUp(self):
        self.dir = os.path.join(os.environ.get("ROS_LOG_DIR", "/tmp"), "lcd_covisibility_%d" % os.getpid())
        os.makedirs(self.dir, exist_ok=True)

    def png(self, name, img, kind=1):
        path = os.path.join(self.dir, name)
        write_png16(path, img, kind)
        return path

    def test_reader_decodes_every_filter(self):
        rng = np.random.RandomState(3)
        img = rng.randint(0, 65536, size=(7, 9)).astype(np.uint16)
        for kind in range(5):
            got = cv.read_png16(self.png("f%d.png" % kind, img, kind))
            np.testing.assert_array_equal(got, img, "filter %d" % kind)

    def test_overlap_of_cameras_before_a_wall(self):
        wall = np.full((H, W), 2000, dtype=np.uint16)  # 2 m everywhere
        # Each camera sees the wall over x in [x0 - 2 * CX / F, x0 + 2 * (W - 1 - CX) / F]
        # (1.97 m either side). Moved by 1 m, the other sees the samples of its own within
        # 0.97 m of its far edge, and so on: the share is the fraction of sample columns whose
        # wall point falls inside the other's view.
        paths = [self.png("a.png", wall), self.png("b.png", wall), self.png("c.png", wall)]
        frames = cv.Frames(paths, [camera_at(0.0), camera_at(1.0), camera_at(0.0, 180.0)], CAMERA, grid=4)
        cols = np.arange(2, W, 4)
        xs = (cols - CX) * 2.0 / F  # the samples' wall points, camera a
        u_in_b = np.rint(F * (xs - 1.0) / 2.0 + CX)
        expected = np.count_nonzero((u_in_b >= 0) & (u_in_b < W)) / float(len(cols))
        self.assertAlmostEqual(frames.overlap(0, 1), expected, places=6)
        self.assertTrue(0.6 < expected < 0.9)
        self.assertAlmostEqual(frames.overlap(0, 0), 1.0)
        self.assertEqual(frames.overlap(0, 2), 0.0)  # facing away: the wall is behind it
        self.assertTrue(frames.covisible(0, 1, 0.5))
        self.assertFalse(frames.covisible(0, 2, 0.01))

    def test_hidden_points_do_not_count(self):
        wall = np.full((H, W), 2000, dtype=np.uint16)
        blocked = wall.copy()
        blocked[:, : W // 2] = 1000  # something 1 m ahead hides the left half of the wall
        frames = cv.Frames([self.png("w.png", wall), self.png("x.png", blocked)],
                           [camera_at(0.0), camera_at(0.0)], CAMERA, grid=4)
        cols = np.arange(2, W, 4)
        self.assertAlmostEqual(frames.overlap(0, 1), np.count_nonzero(cols >= W // 2) / float(len(cols)))
        # The nearer points of x's view are in front of the wall a sees: hidden from a too.
        self.assertAlmostEqual(frames.overlap(1, 0), np.count_nonzero(cols >= W // 2) / float(len(cols)))


if __name__ == "__main__":
    rospy.init_node("lcd_covisibility_test", anonymous=True)
    rostest.rosrun("splam_mm", "lcd_covisibility", Covisibility)
