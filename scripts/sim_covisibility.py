"""Co-visibility ground truth for sim_lcd_sequence (numpy): the share of one frame's scene that
another frame sees, from the registered depth images and the ground-truth camera poses of a
splam_sim_record folder.

overlap(i, j): of frame i's depth samples (a grid of pixels with depth), the fraction that, put in
the world with i's camera pose and projected into camera j, land inside j's image in front of it
with j's depth there agreeing (within 0.05 m + 3% of the range: not hidden behind something j
sees nearer). A pair is co-visible when max(overlap(i, j), overlap(j, i)) >= a threshold: one
view holds that share of the other's scene (a view from closer holds little of the wider one).
"""
import math
import re
import struct
import zlib

import numpy as np


def read_png16(path):
    """Greyscale 16-bit (or 8-bit) non-interlaced PNG as a 2D uint16 array (filters 0-4)."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("%s: not a PNG" % path)
    pos, idat, w, h, depth = 8, [], 0, 0, 8
    while pos + 8 <= len(data):
        n, tag = struct.unpack(">I", data[pos:pos + 4])[0], data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        if tag == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if colour != 0 or interlace != 0 or depth not in (8, 16):
                raise ValueError("%s: only non-interlaced 8/16-bit greyscale" % path)
        elif tag == b"IDAT":
            idat.append(body)
        pos += 12 + n
    bpp = depth // 8
    stride = w * bpp
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), dtype=np.uint8).reshape(h, stride + 1)
    out = np.zeros((h, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.uint8)
    for r in range(h):
        kind, line = raw[r, 0], raw[r, 1:]
        if kind == 0:
            cur = line.copy()
        elif kind == 1:  # Sub: running sum per byte lane, modulo 256
            cur = np.empty(stride, dtype=np.uint8)
            for lane in range(bpp):
                cur[lane::bpp] = np.cumsum(line[lane::bpp], dtype=np.uint8)
        elif kind == 2:
            cur = line + prev
        else:  # Average, Paeth: sequential
            cur = np.zeros(stride, dtype=np.uint8)
            for k in range(stride):
                a = int(cur[k - bpp]) if k >= bpp else 0
                b = int(prev[k])
                c = int(prev[k - bpp]) if k >= bpp else 0
                if kind == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[k] = (int(line[k]) + pred) & 0xFF
        out[r] = cur
        prev = cur
    if bpp == 1:
        return out.astype(np.uint16)
    return (out[:, 0::2].astype(np.uint16) << 8) | out[:, 1::2]


def read_camera(readme_path):
    """(width, height, fx, fy, cx, cy, depth units per metre) from splam_sim_record's README.txt."""
    text = open(readme_path).read()
    m = re.search(r"camera: (\d+)x(\d+) fx ([\d.]+) fy ([\d.]+) cx ([\d.]+) cy ([\d.]+)", text)
    s = re.search(r"depth PNG scale (\d+) per metre", text)
    if not m or not s:
        raise ValueError("%s: no camera line" % readme_path)
    w, h = int(m.group(1)), int(m.group(2))
    return w, h, float(m.group(3)), float(m.group(4)), float(m.group(5)), float(m.group(6)), \
        float(s.group(1))


def pose_matrix(tx, ty, tz, qx, qy, qz, qw):
    """4x4 camera-to-world transform of a TUM pose."""
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = r, (tx, ty, tz)
    return t


class Frames:
    """Depth images and camera poses of the kept frames; overlap(i, j) as the module says."""

    def __init__(self, depth_paths, poses, camera, grid=16):
        self.w, self.h, self.fx, self.fy, self.cx, self.cy, scale = camera
        self.depth = [read_png16(p).astype(np.float32) / scale for p in depth_paths]
        self.poses = poses
        self.world = []  # per frame: the world points of its depth samples (N x 3)
        vs, us = np.mgrid[grid // 2:self.h:grid, grid // 2:self.w:grid]
        for d, t in zip(self.depth, poses):
            z = d[vs, us]
            ok = z > 0
            u, v, z = us[ok], vs[ok], z[ok]
            pc = np.stack([(u - self.cx) * z / self.fx, (v - self.cy) * z / self.fy, z, np.ones_like(z)])
            self.world.append((t @ pc)[:3].T)

    def overlap(self, i, j):
        pts = self.world[i]
        if len(pts) == 0:
            return 0.0
        inv = np.linalg.inv(self.poses[j])
        pc = inv[:3, :3] @ pts.T + inv[:3, 3:4]
        z = pc[2]
        front = z > 0.1
        u = np.full(z.shape, -1, dtype=np.int64)
        v = np.full(z.shape, -1, dtype=np.int64)
        u[front] = np.rint(self.fx * pc[0, front] / z[front] + self.cx).astype(np.int64)
        v[front] = np.rint(self.fy * pc[1, front] / z[front] + self.cy).astype(np.int64)
        inside = front & (u >= 0) & (u < self.w) & (v >= 0) & (v < self.h)
        seen = self.depth[j][v[inside], u[inside]]
        agree = (seen > 0) & (np.abs(seen - z[inside]) <= 0.05 + 0.03 * z[inside])
        return float(np.count_nonzero(agree)) / len(pts)

    def covisible(self, i, j, threshold):
        return max(self.overlap(i, j), self.overlap(j, i)) >= threshold
