#!/usr/bin/env python3
"""Open3D baseline reconstruction: oriented point cloud PLY -> triangle mesh PLY.

Usage:
    open3d_reconstruct.py --method {ball_pivoting,alpha_shape} IN.ply OUT.ply [--threads N]
    open3d_reconstruct.py --version        # prints "open3d_reconstruct <open3d version>"

Normals are taken from the input file; only if it has none are they estimated
(PCA over k=20 nearest neighbours, then consistent tangent-plane orientation).
With h = mean nearest-neighbour distance of the cloud:
    ball_pivoting: radii [h, 2h, 4h]
    alpha_shape:   alpha = 4h
Exit status: 0 on success, 1 if the input is unreadable/empty, the mesh has no
faces or the output cannot be written (message on stderr), 2 on bad usage.
Both methods are deterministic for a given input and Open3D version.
"""
import argparse
import os
import sys

KNN = 20


def fail(msg):
    print("open3d_reconstruct: error: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--method", choices=["ball_pivoting", "alpha_shape"])
    ap.add_argument("input", nargs="?", help="input point cloud (PLY)")
    ap.add_argument("output", nargs="?", help="output triangle mesh (PLY)")
    ap.add_argument("--threads", type=int, default=0,
                    help="OpenMP threads for Open3D (0 = library default)")
    ap.add_argument("--version", action="store_true", help="print version and exit")
    args = ap.parse_args()
    if not args.version and (args.method is None or args.output is None):
        ap.error("--method, IN.ply and OUT.ply are required")
    if args.threads > 0:  # must be set before Open3D (libgomp) is loaded
        os.environ["OMP_NUM_THREADS"] = str(args.threads)

    import open3d as o3d
    if args.version:
        print("open3d_reconstruct " + o3d.__version__)
        return 0

    if not os.path.isfile(args.input):
        fail("cannot read input file: " + args.input)
    pcd = o3d.io.read_point_cloud(args.input)
    if len(pcd.points) == 0:
        fail("input has no points or is unreadable: " + args.input)
    if not pcd.has_normals():
        pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(knn=KNN))
        pcd.orient_normals_consistent_tangent_plane(KNN)

    nn = pcd.compute_nearest_neighbor_distance()
    h = sum(nn) / len(nn) if len(nn) else 0.0
    if not h > 0.0:
        fail("degenerate input: mean nearest-neighbour distance is %g" % h)

    try:
        if args.method == "ball_pivoting":
            radii = o3d.utility.DoubleVector([h, 2.0 * h, 4.0 * h])
            mesh = o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(pcd, radii)
        else:
            mesh = o3d.geometry.TriangleMesh.create_from_point_cloud_alpha_shape(pcd, 4.0 * h)
    except RuntimeError as e:
        fail("%s failed: %s" % (args.method, e))

    if len(mesh.triangles) == 0:
        fail("%s produced an empty mesh (h=%g)" % (args.method, h))
    if not o3d.io.write_triangle_mesh(args.output, mesh, write_ascii=False):
        fail("cannot write output mesh: " + args.output)
    print("open3d_reconstruct: %s h=%g -> %d vertices, %d faces"
          % (args.method, h, len(mesh.vertices), len(mesh.triangles)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
