/*
 * pcl_dss: dss_tsdf -- the TSDF feature volume of one RGB-D frame (Deep Sliding Shapes, section 3.1).
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * dss_tsdf --input <SUN RGB-D frame folder | organised .pcd> --output vol.tsdf|vol.npy [--encoding directional]
 *          [--device cpu|cuda] [--half] [--room-yaw RAD] [--gt-boxes] [--threads N] [--quiet]
 * Writes the volume, <stem>_tsdf.ply (voxels with a surface point within the truncation distance, red behind the
 * surface, blue in front) and <stem>_tsdf.png (those voxels projected into the camera, nearest first).
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_estimation.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/writers.h>

#include "tool_support.h"
#include "tsdf_pictures.h"

#include <pcl/point_types.h>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>

namespace fs = std::filesystem;
using namespace pcl::dss;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

namespace {

using tools::say;

/** Load the input with the tools' loader: a SUN RGB-D frame folder (upright cloud + camera + boxes) or an
 * organised PCD (camera frame, intrinsics fitted to the cloud). Returns the cloud in the frame given by \a frame. */
Cloud::Ptr
loadInput (const std::string& input, CameraModel& cam, PointFrame& frame, OrientedBox3DVector& boxes)
{
  FrameSourceOptions fo;
  fo.cloud_frame = PointFrame::UPRIGHT;
  InputFrame in = loadInputFrame (input, fo);
  if (!in.frame.depth.empty ()) {
    cam = in.frame.camera;
    boxes = in.frame.boxes;
    frame = PointFrame::UPRIGHT;
    return in.cloud;
  }
  const Cloud& cloud = *in.cloud;
  if (!cloud.isOrganized ())
    throw IOError (input, "the PCD cloud is not organised (the TSDF sign needs the depth image)");
  std::vector<float> xyz (3 * cloud.size ());
  for (std::size_t i = 0; i < cloud.size (); ++i) {
    const auto& p = cloud[i];
    xyz[3 * i] = p.x, xyz[3 * i + 1] = p.y, xyz[3 * i + 2] = p.z;
  }
  cam = estimateCameraFromOrganized (xyz.data (), cloud.width, cloud.height);
  frame = PointFrame::CAMERA;
  return in.cloud;
}

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_tsdf: the directional TSDF volume of an RGB-D frame (Deep Sliding Shapes), with PLY and PNG "
               "pictures of the voxels near the observed surface"};
  tools::setToolName ("dss_tsdf");
  tools::CommonFlags flags;
  flags.threads = 0;
  tools::CommonFlagHelp help;
  help.input = "SUN RGB-D frame folder, or an organised .pcd (camera frame)";
  help.output = "volume file: .tsdf (header + all grids, docs/tsdf.md) or .npy (float32 C x X x Y x Z, first grid); "
                "<stem>_tsdf.ply and <stem>_tsdf.png are written beside it";
  help.device = "cpu | cuda";
  help.devices = {"cpu", "cuda"};
  tools::addCommonFlags (app, flags, help);
  app.get_option ("--input")->required ();
  app.get_option ("--output")->required ();
  std::string encoding = "directional";
  bool half = false, gt_boxes = false;
  float room_yaw = 0.f, truncation = 2.f;
  app.add_option ("--encoding", encoding, "directional | projective | single | directional_rgb")
      ->check (CLI::IsMember ({"directional", "projective", "single", "directional_rgb"}))
      ->capture_default_str ();
  app.add_option ("--room-yaw", room_yaw, "room yaw in radians: the scene grid's x axis direction in the upright frame")
      ->check (tools::finiteIn (-2 * M_PI, 2 * M_PI));
  app.add_option ("--truncation", truncation, "truncation in voxels")
      ->check (tools::finiteIn (0.1, 100))
      ->capture_default_str ();
  app.add_flag ("--half", half, "store IEEE half values in the .tsdf file");
  app.add_flag ("--gt-boxes", gt_boxes,
                "volumes over the frame's annotated boxes (padded x1.25, 30^3) instead of the scene grid");
  CLI11_PARSE (app, argc, argv);
  const std::string &input = flags.input, &output = flags.output, &device = flags.device;
  const int threads = flags.threads;

  try {
    const std::string ext = fs::path (output).extension ().string ();
    if (ext != ".tsdf" && ext != ".npy")
      throw InvalidInput ("[dss_tsdf] --output must end in .tsdf or .npy: " + output);
    const double t0 = tools::now ();
    say ("reading " + input);
    CameraModel cam;
    PointFrame frame;
    OrientedBox3DVector boxes;
    Cloud::Ptr cloud = loadInput (input, cam, frame, boxes);
    say ("cloud " + std::to_string (cloud->width) + "x" + std::to_string (cloud->height) + " ("
         + tools::fixed (tools::now () - t0, 2) + " s)");
    if (gt_boxes && boxes.empty ())
      throw InvalidInput ("[dss_tsdf] --gt-boxes: the input has no annotated boxes");
    // the outputs are checked (folder made, writable) before the work and renamed into place together after it
    const fs::path stem = fs::path (output).parent_path () / fs::path (output).stem ();
    const std::string ply = stem.string () + "_tsdf.ply", png = stem.string () + "_tsdf.png";
    tools::OutputFiles outs ({output, ply, png});

    TSDFEstimation<pcl::PointXYZRGB> est;
    est.setInputCloud (cloud);
    est.setCloudFrame (frame);
    est.setCameraModel (cam);
    est.setEncoding (parseEncoding (encoding));
    est.setTruncation (truncation);
    est.setHalfPrecision (half);
    est.setNumberOfThreads (threads);
    est.setDevice (device == "cuda" ? TSDFDevice::CUDA : TSDFDevice::CPU);
    TSDFVolume vol;
    if (gt_boxes) {
      est.setBoxes (boxes);
      say ("computing " + encoding + " TSDF of " + std::to_string (boxes.size ()) + " boxes x 30^3 on " + device);
      est.compute (vol);
    } else {
      // the scene volume in x slabs, so that progress and an ETA can be shown
      const VoxelGrid full = VoxelGrid::sceneDefault ();
      const int slabs = device == "cpu" ? 8 : 1;
      const int step = (full.dims.x () + slabs - 1) / slabs;
      say ("computing " + encoding + " TSDF, scene grid 208x208x100 @ 2.5 cm on " + device);
      const double tc = tools::now ();
      tools::Progress bar (static_cast<std::size_t> (slabs), "slabs");
      for (int s = 0, x0 = 0; x0 < full.dims.x (); ++s, x0 += step) {
        VoxelGrid part = full;
        part.dims.x () = std::min (step, full.dims.x () - x0);
        part.origin.x () = full.origin.x () + x0 * full.voxel_size;
        est.setSceneGrid (part);
        est.setRoomYaw (room_yaw);
        TSDFVolume pv;
        est.compute (pv);
        if (s == 0) {
          vol = pv;
          vol.dims = full.dims;
          vol.grids[0] = TSDFGrid::fromVoxelGrid (full, room_yaw);
          vol.resize (1);
        }
        const std::size_t plane = static_cast<std::size_t> (full.dims.y ()) * full.dims.z ();
        const std::size_t n = part.dims.x () * plane;
        for (int c = 0; c < vol.channels; ++c) {
          const std::size_t dst = vol.index (0, c, x0, 0, 0), src = pv.index (0, c, 0, 0, 0);
          if (vol.half)
            std::copy_n (pv.half_data.begin () + src, n, vol.half_data.begin () + dst);
          else
            std::copy_n (pv.data.begin () + src, n, vol.data.begin () + dst);
        }
        if (slabs > 1)
          bar.update (static_cast<std::size_t> (s + 1), s + 1 == slabs);
      }
      say ("TSDF in " + tools::fixed (tools::now () - tc, 2) + " s");
    }

    if (ext == ".tsdf")
      saveTSDFVolume (outs.staged (0), vol);
    else
      saveTSDFNpy (outs.staged (0), vol, 0);
    const Cloud near = samples::nearSurfaceCloud (vol);
    if (!near.empty ())
      writeCloudPLY (outs.staged (1), near);
    writePNG (outs.staged (2), samples::renderSplats (near, *cloud, cam));
    outs.commit ();
    say ("wrote " + output + ", "
         + (near.empty () ? "no PLY (no voxel has a surface point within the truncation distance)"
                          : ply + " (" + std::to_string (near.size ()) + " near-surface voxels)")
         + ", " + png);
  } catch (const pcl::dss::Exception& e) {
    std::cerr << "dss_tsdf: " << e.what () << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "dss_tsdf: " << e.what () << std::endl;
    return 1;
  }
  return 0;
}
