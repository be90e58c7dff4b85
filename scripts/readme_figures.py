#!/usr/bin/python3
"""The README's pictures, from products made by eogs (not a test, not part of the build).

    scripts/readme_figures.py DSM.tif MESH.ply OUT_DIR

writes OUT_DIR/dsm.png (the DSM as a colour ramp under a hillshade, nodata white) and
OUT_DIR/mesh.png (the mesh over the DSM's valid area seen obliquely from the south-west,
Lambert-shaded from its vertex normals, vertex colours when the PLY has them). Needs Debian's python3-gdal and python3-numpy.
The mesh is drawn by splatting 7 points of each face into a depth buffer (faces of about a
pixel), which is enough for a picture of a ~1 M-face city block.
"""
import os
import sys

import numpy as np
from osgeo import gdal

gdal.UseExceptions()


def write_png(path, rgb):
    """rgb: uint8 [H, W, 3]."""
    h, w, _ = rgb.shape
    mem = gdal.GetDriverByName("MEM").Create("", w, h, 3, gdal.GDT_Byte)
    for b in range(3):
        mem.GetRasterBand(b + 1).WriteArray(rgb[:, :, b])
    gdal.GetDriverByName("PNG").CreateCopy(path, mem)


def ramp(t):
    """A terrain-like colour ramp, t in [0, 1] -> float RGB [..., 3]."""
    stops = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    colours = np.array([[0.19, 0.33, 0.58], [0.27, 0.62, 0.45], [0.93, 0.86, 0.45],
                        [0.80, 0.45, 0.22], [0.98, 0.98, 0.98]])
    return np.stack([np.interp(t, stops, colours[:, c]) for c in range(3)], axis=-1)


def valid_window(dsm_path):
    """The DSM's heights cropped to the bounding box of its valid cells, with the UTM bounds
    (xmin, ymin, xmax, ymax) of that box."""
    ds = gdal.Open(dsm_path)
    z = ds.GetRasterBand(1).ReadAsArray().astype(np.float64)
    gt = ds.GetGeoTransform()
    rows, cols = np.nonzero(np.isfinite(z))
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    bounds = (gt[0] + c0 * gt[1], gt[3] + r1 * gt[5], gt[0] + c1 * gt[1], gt[3] + r0 * gt[5])
    return z[r0:r1, c0:c1], gt, bounds


def dsm_figure(dsm_path, out_path):
    z, gt, _ = valid_window(dsm_path)
    valid = np.isfinite(z)
    lo, hi = np.percentile(z[valid], [1, 99])
    filled = np.where(valid, z, lo)
    gy, gx = np.gradient(filled, abs(gt[5]), gt[1])
    # Hillshade, sun from the north-west 45° up (GDAL's gdaldem default).
    az, alt = np.radians(315.0), np.radians(45.0)
    slope = np.arctan(np.hypot(gx, gy))
    aspect = np.arctan2(-gx, gy)
    shade = np.sin(alt) * np.cos(slope) + np.cos(alt) * np.sin(slope) * np.cos(az - aspect)
    shade = np.clip(shade, 0, 1)
    colour = ramp(np.clip((filled - lo) / max(hi - lo, 1e-6), 0, 1))
    rgb = colour * (0.35 + 0.65 * shade[..., None])
    rgb[~valid] = 1.0
    write_png(out_path, (np.clip(rgb, 0, 1) * 255).astype(np.uint8))


def read_ply(path):
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii").strip()
            header.append(line)
            if line == "end_header":
                break
        data = f.read()
    if "format binary_little_endian 1.0" not in header:
        sys.exit(f"{path}: expected a binary little-endian PLY")
    types = {"double": "<f8", "float": "<f4", "uchar": "u1", "int": "<i4", "uint": "<u4"}
    vertex_fields, num_vertices, num_faces = [], 0, 0
    element = None
    for line in header:
        parts = line.split()
        if parts[:1] == ["element"]:
            element = parts[1]
            if element == "vertex":
                num_vertices = int(parts[2])
            elif element == "face":
                num_faces = int(parts[2])
        elif parts[:1] == ["property"] and element == "vertex":
            vertex_fields.append((parts[2], types[parts[1]]))
    vertices = np.frombuffer(data, dtype=np.dtype(vertex_fields), count=num_vertices)
    offset = vertices.nbytes
    # Faces: uchar count (3) then 3 int indices, 13 bytes each.
    face_dtype = np.dtype([("n", "u1"), ("i", "<i4", (3,))])
    faces = np.frombuffer(data, dtype=face_dtype, count=num_faces, offset=offset)
    if np.any(faces["n"] != 3):
        sys.exit(f"{path}: expected triangles only")
    return vertices, faces["i"]


def mesh_figure(ply_path, bounds, out_path, width=1200):
    v, f = read_ply(ply_path)
    p = np.stack([v["x"], v["y"], v["z"]], axis=1)
    # The faces over the DSM's valid area only (the fused volume is larger than the scene).
    centre = p[f].mean(axis=1)
    inside = ((centre[:, 0] >= bounds[0]) & (centre[:, 0] <= bounds[2]) &
              (centre[:, 1] >= bounds[1]) & (centre[:, 1] <= bounds[3]))
    f = f[inside]
    p -= p[f].reshape(-1, 3).mean(axis=0)
    n = np.stack([v["nx"], v["ny"], v["nz"]], axis=1).astype(np.float64)
    has_colour = "red" in v.dtype.names
    c = (np.stack([v["red"], v["green"], v["blue"]], axis=1) / 255.0
         if has_colour else np.full((len(v), 3), 0.8))
    # Viewer at azimuth 225° (south-west), 40° above the horizon, orthographic.
    az, el = np.radians(225.0), np.radians(40.0)
    view_dir = -np.array([np.sin(az) * np.cos(el), np.cos(az) * np.cos(el), np.sin(el)])
    right = np.array([-np.cos(az), np.sin(az), 0.0])
    up = np.cross(right, view_dir)
    # Each face drawn as 7 points (corners, edge midpoints, centroid) so that faces of about
    # one pixel leave no gaps.
    corners = p[f]
    weights = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [.5, .5, 0], [0, .5, .5], [.5, 0, .5],
                        [1 / 3, 1 / 3, 1 / 3]])
    points = np.einsum("kj,fjc->fkc", weights, corners)  # [faces, 7, 3]
    face_of_point = np.repeat(np.arange(len(f)), len(weights))
    points = points.reshape(-1, 3)
    x_img, y_img = points @ right, points @ up
    depth = points @ view_dir
    scale = (width - 1) / (x_img.max() - x_img.min())
    height = int((y_img.max() - y_img.min()) * scale) + 1
    col = ((x_img - x_img.min()) * scale).astype(np.int64)
    row = ((y_img.max() - y_img) * scale).astype(np.int64)
    # Nearest face per pixel (depth grows away from the viewer): the first of each pixel once
    # sorted by depth.
    order = np.argsort(depth, kind="stable")
    pixel, first = np.unique(row[order] * width + col[order], return_index=True)
    order = order[first]
    image = np.ones((height * width, 3))
    light = np.array([-0.4, 0.5, 0.77])
    light /= np.linalg.norm(light)
    face_n = n[f].mean(axis=1)
    face_n /= np.maximum(np.linalg.norm(face_n, axis=1, keepdims=True), 1e-9)
    face_n *= np.sign(face_n[:, 2:3] + 1e-9)  # normals point up for the lighting
    lambert = np.clip(face_n @ light, 0, 1)
    shade = (c[f].mean(axis=1) * (0.3 + 0.7 * lambert[:, None]))[face_of_point[order]]
    image[pixel] = shade
    rgb = image.reshape(height, width, 3)
    write_png(out_path, (np.clip(rgb, 0, 1) * 255).astype(np.uint8))


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    dsm_path, ply_path, out_dir = sys.argv[1:]
    os.makedirs(out_dir, exist_ok=True)
    dsm_figure(dsm_path, os.path.join(out_dir, "dsm.png"))
    mesh_figure(ply_path, valid_window(dsm_path)[2], os.path.join(out_dir, "mesh.png"))


if __name__ == "__main__":
    main()
