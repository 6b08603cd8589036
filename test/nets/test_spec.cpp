/*
 * pcl_dss: tests of the net specs in models/ (the paper's RPN / ORN and the compact variants) and of spec
 * errors (cycles, unknown layers, missing bottoms). Shapes, parameter counts and FLOPs are checked against an
 * independent shape walk over the JSON written here.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "io_test_utils.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/solver.h>

#include <gtest/gtest.h>

#include <dss_test_utils.h>

#include <fstream>

using namespace pcl::dss;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json
loadModel (const std::string& name)
{
  std::ifstream in (pcl::dss::test::sourceDir () / "models" / (name + ".json"));
  EXPECT_TRUE (in.good ()) << name;
  return json::parse (in);
}

std::vector<int64_t>
perAxis (const json& p, const char* key, std::size_t rank, int64_t def)
{
  if (!p.contains (key))
    return std::vector<int64_t> (rank, def);
  if (p[key].is_number ())
    return std::vector<int64_t> (rank, p[key].get<int64_t> ());
  return p[key].get<std::vector<int64_t>> ();
}

/** Reference shape walk (layers are in topological order in our model files): blob shapes, parameter count,
 * multiply-adds of Conv and InnerProduct. */
struct Walk
{
  std::map<std::string, Shape> shapes;
  int64_t params = 0;
  double macs = 0;
  std::map<std::string, Shape> param_shapes;

  explicit Walk (const json& spec)
  {
    for (const json& l : spec["layers"]) {
      const std::string type = l["type"], name = l["name"];
      const json p = l.value ("params", json::object ());
      std::vector<Shape> in;
      for (const auto& b : l.value ("bottoms", json::array ()))
        in.push_back (shapes.at (b.get<std::string> ()));
      Shape out;
      if (type == "Input")
        out = p["shape"].get<Shape> ();
      else if (type == "Conv" || type == "Pool") {
        const Shape& x = in.at (0);
        const std::size_t r = x.size () - 2;
        const auto k = perAxis (p, "kernel", r, 1);
        const auto s = perAxis (p, "stride", r, type == "Pool" ? k[0] : 1);
        const auto pad = perAxis (p, "pad", r, 0);
        out = Shape{x[0], type == "Conv" ? p["num_output"].get<int64_t> () : x[1]};
        int64_t kvol = 1, ovol = 1;
        for (std::size_t i = 0; i < r; ++i) {
          out.push_back ((x[2 + i] + 2 * pad[i] - k[i]) / s[i] + 1);
          kvol *= k[i];
          ovol *= out.back ();
        }
        if (type == "Conv") {
          Shape w = {out[1], x[1]};
          w.insert (w.end (), k.begin (), k.end ());
          param_shapes[name + ".weight"] = w;
          param_shapes[name + ".bias"] = {out[1]};
          params += out[1] * x[1] * kvol + out[1];
          macs += static_cast<double> (x[0]) * out[1] * x[1] * kvol * ovol;
        }
      }
      else if (type == "InnerProduct") {
        const Shape& x = in.at (0);
        int64_t i = 1;
        for (std::size_t d = 1; d < x.size (); ++d)
          i *= x[d];
        const int64_t o = p["num_output"];
        out = Shape{x[0], o};
        param_shapes[name + ".weight"] = {o, i};
        param_shapes[name + ".bias"] = {o};
        params += o * i + o;
        macs += static_cast<double> (x[0]) * o * i;
      }
      else if (type == "Dropout" || type == "ReLU")
        out = in.at (0);
      else if (type == "Concat") {
        out = in.at (0);
        out[1] = 0;
        for (const auto& s : in)
          out[1] += s[1];
      }
      else if (type == "ROIPooling")
        out = Shape{in.at (1)[0], in.at (0)[1], p.value ("pooled_h", 7), p.value ("pooled_w", 7)};
      else
        ADD_FAILURE () << "reference walk does not know " << type;
      shapes[l["tops"][0].get<std::string> ()] = out;
    }
  }
};

int64_t
netParams (const Net& net)
{
  int64_t n = 0;
  for (const auto& kv : net.params ())
    n += kv.second.blob->data.numel ();
  return n;
}

void
checkAgainstWalk (const Net& net, const Walk& w)
{
  for (const auto& kv : w.shapes)
    EXPECT_EQ (net.blob (kv.first).data.shape (), kv.second) << kv.first;
  const auto params = net.params ();
  EXPECT_EQ (params.size (), w.param_shapes.size ());
  for (const auto& kv : w.param_shapes) {
    ASSERT_TRUE (params.count (kv.first)) << kv.first;
    EXPECT_EQ (params.at (kv.first).blob->data.shape (), kv.second) << kv.first;
  }
  EXPECT_EQ (netParams (net), w.params);
  // Net::flops counts 2 per multiply-add of Conv / InnerProduct plus small terms (bias, ReLU, pooling).
  EXPECT_GE (net.flops (), 2.0 * w.macs * 0.999);
  EXPECT_LE (net.flops (), 2.0 * w.macs * 1.02);
}

std::string
invalidOf (const json& spec)
{
  try {
    Net net (spec, makeCPUBackend (1));
  }
  catch (const InvalidInput& e) {
    return e.what ();
  }
  catch (const std::exception& e) {
    return std::string ("WRONG EXCEPTION: ") + e.what ();
  }
  return "NO EXCEPTION";
}

} // namespace

TEST (ModelSpecs, RpnPaperMatchesTheDesign)
{
  const json spec = loadModel ("rpn_paper");
  const Walk w (spec);
  Net net (spec, makeCPUBackend (1), Phase::Test);
  checkAgainstWalk (net, w);
  // DESIGN.md: 3 x 208 x 208 x 100 in; pool2 52 x 52 x 25; both levels' heads on the 53 x 53 x 26 anchor grid
  EXPECT_EQ (net.blob ("data").data.shape (), (Shape{1, 3, 208, 208, 100}));
  EXPECT_EQ (net.blob ("pool2").data.shape (), (Shape{1, 192, 52, 52, 25}));
  EXPECT_EQ (net.blob ("score_l1").data.shape (), (Shape{1, 2 * 4, 53, 53, 26}));
  EXPECT_EQ (net.blob ("bbox_l1").data.shape (), (Shape{1, 6 * 4, 53, 53, 26}));
  EXPECT_EQ (net.blob ("conv3").data.shape (), (Shape{1, 384, 52, 52, 25}));
  EXPECT_EQ (net.blob ("score_l2").data.shape (), (Shape{1, 2 * 15, 53, 53, 26}));
  EXPECT_EQ (net.blob ("bbox_l2").data.shape (), (Shape{1, 6 * 15, 53, 53, 26}));
  EXPECT_EQ ((19 * 53 * 53 * 26), 1387646); // anchors = level-1 + level-2 heads' positions
  EXPECT_GT (net.flops (), 1.9e12);         // "about 2 TFLOP"
  EXPECT_LT (net.flops (), 2.1e12);
}

/** The spec with the fc layers narrowed (the conv trunk and every other shape unchanged): building the full
 * ORN means initialising 100-200 M parameters, too slow for a unit test under the sanitizers. */
static json
narrowFc (json spec)
{
  for (auto& l : spec["layers"])
    if (l["type"] == "InnerProduct" && l["params"]["num_output"].get<int> () > 120)
      l["params"]["num_output"] = l["params"]["num_output"].get<int> () / 64;
  return spec;
}

TEST (ModelSpecs, OrnPaperMatchesTheDesign)
{
  const json spec = loadModel ("orn_paper");
  const Walk w (spec); // the file as it is
  EXPECT_EQ (w.shapes.at ("conv1"), (Shape{1, 96, 28, 28, 28}));
  EXPECT_EQ (w.shapes.at ("pool2"), (Shape{1, 192, 6, 6, 6}));
  EXPECT_EQ (w.shapes.at ("conv3"), (Shape{1, 384, 4, 4, 4}));
  EXPECT_EQ (w.param_shapes.at ("fc1.weight"), (Shape{4096, 24576})); // the paper's 24576 x 4096
  EXPECT_EQ (w.param_shapes.at ("fc2.weight"), (Shape{1000, 4096}));
  EXPECT_EQ (w.shapes.at ("cls_score"), (Shape{1, 20}));
  EXPECT_EQ (w.shapes.at ("bbox_pred"), (Shape{1, 120}));
  EXPECT_GT (w.params, 100000000); // ~100 M parameters
  EXPECT_LT (w.params, 110000000);
  // the net agrees with the walk on the same topology
  const json thin = narrowFc (spec);
  Net net (thin, makeCPUBackend (1), Phase::Test);
  checkAgainstWalk (net, Walk (thin));
  EXPECT_EQ (net.params ().at ("fc1.weight").blob->data.shape (), (Shape{64, 24576}));
}

TEST (ModelSpecs, OrnPaperRgbdAddsTheImageBranch)
{
  const json spec = loadModel ("orn_paper_rgbd");
  const Walk w (spec);
  EXPECT_EQ (w.shapes.at ("roi_pool"), (Shape{1, 512, 7, 7}));
  EXPECT_EQ (w.param_shapes.at ("fc_img.weight"), (Shape{4096, 512 * 7 * 7}));
  EXPECT_EQ (w.shapes.at ("concat"), (Shape{1, 8192}));
  EXPECT_EQ (w.param_shapes.at ("fc2.weight"), (Shape{1000, 8192}));
  EXPECT_EQ (w.param_shapes.at ("fc1.weight"), (Shape{4096, 24576}));
  const json thin = narrowFc (spec);
  Net net (thin, makeCPUBackend (1), Phase::Test);
  checkAgainstWalk (net, Walk (thin));
  EXPECT_EQ (net.blob ("roi_pool").data.shape (), (Shape{1, 512, 7, 7}));
}

TEST (ModelSpecs, CompactVariantsRunAndFitInTwentyMegabytes)
{
  const fs::path dir = pcl::dss::test::tempDir ("spec_compact");
  for (const std::string name : {"rpn_compact", "orn_compact"}) {
    json spec = loadModel (name);
    const Walk full (spec);
    Net net (spec, makeCPUBackend (1), Phase::Test);
    checkAgainstWalk (net, full);
    const std::string path = (dir / (name + ".safetensors")).string ();
    saveWeights (net, path, DType::Float16);
    EXPECT_LT (fs::file_size (path), 20u * 1000u * 1000u) << name;
    EXPECT_EQ (readSafetensors (path).tensors.size (), net.params ().size ());

    // forward on a small input (the RPN on a 40 x 40 x 20 crop, the ORN on 2 proposals): shapes follow the walk
    // and the outputs are finite
    Shape in = name == "rpn_compact" ? Shape{1, 3, 40, 40, 20} : Shape{2, 3, 30, 30, 30};
    spec["layers"][0]["params"]["shape"] = in;
    const Walk small (spec);
    net.reshapeInput ("data", in);
    std::mt19937_64 rng (1);
    pcl::dss::test::fillInputs (net, rng);
    net.forward ();
    for (const auto& out : net.outputNames ()) {
      EXPECT_EQ (net.blob (out).data.shape (), small.shapes.at (out)) << name << " " << out;
      for (float v : net.blob (out).data.toVector ())
        ASSERT_TRUE (std::isfinite (v)) << name << " " << out;
    }
  }
  fs::remove_all (dir);
}

TEST (ModelSpecs, CompactOrnTrainsWithLossesAppended)
{
  // How a trainer uses the specs: append the inputs and losses (docs/nets.md, Models) and run the solver.
  json spec = loadModel ("orn_compact");
  const int R = 4;
  spec["layers"][0]["params"]["shape"] = {R, 3, 30, 30, 30};
  spec["layers"].push_back ({{"name", "label"}, {"type", "Input"}, {"tops", {"label"}}, {"params", {{"shape", {R}}}}});
  spec["layers"].push_back (
      {{"name", "bbox_target"}, {"type", "Input"}, {"tops", {"bbox_target"}}, {"params", {{"shape", {R, 120}}}}});
  spec["layers"].push_back (
      {{"name", "bbox_weight"}, {"type", "Input"}, {"tops", {"bbox_weight"}}, {"params", {{"shape", {R, 120}}}}});
  spec["layers"].push_back ({{"name", "loss_cls"}, {"type", "SoftmaxWithLoss"}, {"bottoms", {"cls_score", "label"}},
                             {"tops", {"loss_cls"}}});
  spec["layers"].push_back ({{"name", "loss_bbox"},
                             {"type", "SmoothL1Loss"},
                             {"bottoms", {"bbox_pred", "bbox_target", "bbox_weight"}},
                             {"tops", {"loss_bbox"}}});
  auto net = std::make_shared<Net> (spec, makeCPUBackend (1), Phase::Train, 3);
  SolverParams sp;
  sp.base_lr = 1e-3f;
  SGDSolver solver (net, sp);
  std::mt19937_64 rng (2);
  std::uniform_int_distribution<int> cls (0, 19);
  std::normal_distribution<float> g (0.f, 1.f);
  auto fill = [&] (const std::string& name, const std::function<float (std::size_t)>& f) {
    Tensor& t = net->blob (name).data;
    std::vector<float> v (static_cast<std::size_t> (t.numel ()));
    for (std::size_t i = 0; i < v.size (); ++i)
      v[i] = f (i);
    t.copyFrom (Tensor::fromVector (t.shape (), v));
  };
  std::vector<int> labels;
  for (int i = 0; i < R; ++i)
    labels.push_back (cls (rng));
  fill ("data", [&] (std::size_t) { return g (rng); });
  fill ("label", [&] (std::size_t i) { return static_cast<float> (labels[i]); });
  fill ("bbox_target", [&] (std::size_t) { return 0.5f * g (rng); });
  // the box loss only counts the offsets of each proposal's own class
  fill ("bbox_weight", [&] (std::size_t i) { return static_cast<int> (i % 120 / 6) == labels[i / 120] ? 1.f : 0.f; });
  const auto before = net->params ().at ("fc1.weight").blob->data.clone ();
  const float l0 = solver.step ();
  float l = l0;
  for (int i = 0; i < 5; ++i)
    l = solver.step ();
  EXPECT_TRUE (std::isfinite (l0));
  EXPECT_LT (l, l0);
  EXPECT_FALSE (pcl::dss::test::bitEqual (before, net->params ().at ("fc1.weight").blob->data));
}

TEST (ModelSpecs, BadSpecsGiveClearErrors)
{
  auto base = [] { return pcl::dss::test::tinySpec (4, 3, false); };
  auto has = [] (const std::string& e, const std::string& what) {
    return e.find (what) != std::string::npos && e.find ("WRONG") == std::string::npos && e != "NO EXCEPTION";
  };
  EXPECT_EQ (invalidOf (base ()), "NO EXCEPTION");
  {
    json s = base (); // fc1 <- fc2 <- fc1: a cycle
    for (auto& l : s["layers"])
      if (l["name"] == "fc1")
        l["bottoms"] = {"fc2"};
    EXPECT_PRED2 (has, invalidOf (s), "cycle");
  }
  {
    json s = base ();
    s["layers"][2]["type"] = "Conv4D";
    EXPECT_PRED2 (has, invalidOf (s), "Conv4D");
    EXPECT_PRED2 (has, invalidOf (s), "conv1");
  }
  {
    json s = base ();
    s["layers"][3]["bottoms"] = {"nothing"};
    EXPECT_PRED2 (has, invalidOf (s), "nothing");
  }
  {
    json s = base ();
    s["layers"][3]["tops"] = {"conv1"}; // pool1 claims conv1's top
    EXPECT_PRED2 (has, invalidOf (s), "conv1");
  }
  {
    json s = base ();
    s["layers"][4]["params"]["num_output"] = -3;
    EXPECT_PRED2 (has, invalidOf (s), "fc1");
  }
  {
    json s = base ();
    s["layers"][3]["params"]["kernel"] = 9; // pooling window larger than the 6^3 input
    EXPECT_PRED2 (has, invalidOf (s), "pool1");
  }
  EXPECT_PRED2 (has, invalidOf (json::array ()), "");
  EXPECT_PRED2 (has, invalidOf (json ({{"layers", 3}})), "");

  // files
  const fs::path dir = pcl::dss::test::tempDir ("spec_files");
  const std::string bad = (dir / "bad.json").string ();
  {
    std::ofstream (bad) << "{\"layers\": [";
  }
  for (const std::string& p : {bad, (dir / "missing.json").string ()}) {
    try {
      Net::fromFile (p, makeCPUBackend (1));
      ADD_FAILURE () << "no error for " << p;
    }
    catch (const IOError& e) {
      EXPECT_NE (std::string (e.what ()).find (p), std::string::npos) << e.what ();
    }
  }
  fs::remove_all (dir);
}
