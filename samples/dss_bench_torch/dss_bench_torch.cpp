/*
 * dss_bench_torch: the paper's RPN forward (models/rpn_paper.json, 3 x 208 x 208 x 100) on pcl_dss's CPU backend
 * and on libtorch (CPU), side by side in one run, with the same weights and input; checks that the outputs agree.
 *
 * Each side runs in its own child process (forked before either starts a thread pool), so that each one's peak
 * resident memory is its own: the pcl_dss child builds the net, draws the weights (He-normal, random biases) from
 * --seed, saves them as safetensors and runs; the libtorch child reads those weights, builds the same layers from
 * the same JSON spec (Conv -> torch::conv3d [+ relu_], Pool -> torch::max_pool3d) and runs under InferenceMode,
 * freeing each activation after its last reader as the pcl_dss test-phase plan does. Both sides use --threads
 * intra-op threads. The parent compares the outputs and prints one table: wall time and CPU time (user + system,
 * all threads) per pass, and each side's peak resident set.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "bench_nets_rpn.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/layer.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/weights.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

using namespace pcl::dss;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Options
{
  std::string model;
  std::string output;
  std::string device = "cpu";
  int threads = 2;
  unsigned seed = 1;
  int iterations = 2;
  int warmup = 1;
  std::vector<std::int64_t> shape; // D H W of the input (empty: the spec's)
  double tolerance = 1e-4;
  bool quiet = false;
  std::string tmp;
};

double
seconds (Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double> (b - a).count ();
}

json
readJson (const std::string& path)
{
  std::ifstream in (path);
  if (!in)
    throw IOError (path, "cannot open");
  try {
    return json::parse (in);
  }
  catch (const json::exception& e) {
    throw IOError (path, std::string ("not valid JSON: ") + e.what ());
  }
}

void
writeJson (const std::string& path, const json& j)
{
  const std::string s = j.dump (1);
  writeFileAtomic (path, std::vector<std::uint8_t> (s.begin (), s.end ()));
}

/** The spec with its Input "data" resized to the --shape option (batch and channels kept). */
json
loadSpec (const Options& o)
{
  json spec = readJson (o.model);
  if (!o.shape.empty ())
    for (auto& l : spec.at ("layers"))
      if (l.value ("type", "") == "Input" && l.at ("tops").at (0) == "data") {
        auto s = l.at ("params").at ("shape").get<std::vector<std::int64_t>> ();
        if (s.size () != 2 + o.shape.size ())
          throw InvalidInput ("--shape: the spec's input has rank " + std::to_string (s.size ()));
        std::copy (o.shape.begin (), o.shape.end (), s.begin () + 2);
        l["params"]["shape"] = s;
      }
  return spec;
}

/** Times passes of \a fn: warm-up first, then the timed ones; progress lines with an ETA. */
template <typename Fn>
void
timePasses (const Options& o, const char* side, Fn fn, std::vector<double>& wall, std::vector<double>& cpu)
{
  const int total = o.warmup + o.iterations;
  for (int i = 0; i < total; ++i) {
    const auto a = Clock::now ();
    const double c0 = dss_bench::cpuSeconds ();
    fn ();
    const double s = seconds (a, Clock::now ()), c = dss_bench::cpuSeconds () - c0;
    if (i >= o.warmup) {
      wall.push_back (s);
      cpu.push_back (c);
    }
    if (!o.quiet) {
      std::fprintf (stderr, "[%s] pass %d/%d%s: %.2f s wall, %.2f s cpu", side, i + 1, total,
                    i < o.warmup ? " (warm-up)" : "", s, c);
      if (i + 1 < total)
        std::fprintf (stderr, " (ETA %.0f s)", s * (total - i - 1));
      std::fprintf (stderr, "\n");
    }
  }
}

// ----------------------------------------------------------------------------------------------------------------
// pcl_dss side
int
runOurs (const Options& o)
{
  const json spec = loadSpec (o);
  const auto t0 = Clock::now ();
  Net net (spec, makeCPUBackend (o.threads), Phase::Test, o.seed);
  // He-normal weights come from the seed; biases get small random values so that they are compared too
  std::mt19937 rng (o.seed + 7);
  std::uniform_real_distribution<float> u (-0.1f, 0.1f);
  for (auto& kv : net.params ())
    if (kv.first.size () > 5 && kv.first.compare (kv.first.size () - 5, 5, ".bias") == 0) {
      Tensor& b = kv.second.blob->data;
      std::vector<float> v (static_cast<std::size_t> (b.numel ()));
      for (auto& x : v)
        x = u (rng);
      b.copyFrom (Tensor::fromVector (b.shape (), v));
    }
  saveWeights (net, o.tmp + "/weights.safetensors");
  dss_bench::fillInput (net.blob (net.inputNames ().at (0)).data, o.seed);
  const double setup = seconds (t0, Clock::now ());

  std::vector<double> wall, cpu;
  timePasses (o, "pcl_dss", [&] { net.forward (); }, wall, cpu);
  WeightFile out;
  for (const auto& name : net.outputNames ()) {
    const Tensor& t = net.blob (name).data;
    out.add (WeightRecord::fromFloat (name, t.shape (), t.toVector (), DType::Float32));
  }
  writeSafetensors (o.tmp + "/out_pcl_dss.safetensors", out);
  const auto mem = net.memory ();
  writeJson (o.tmp + "/pcl_dss.json", {{"wall_s", wall},
                                       {"cpu_s", cpu},
                                       {"setup_s", setup},
                                       {"peak_rss_MiB", dss_bench::peakRssMiB ()},
                                       {"net_MiB", static_cast<double> (mem.total ()) / (1024.0 * 1024.0)},
                                       {"net_memory", mem.toString ()},
                                       {"gflop", net.flops () / 1e9},
                                       {"backend", net.backend ().name ()}});
  return 0;
}

// ----------------------------------------------------------------------------------------------------------------
// libtorch side: the same spec, interpreted layer by layer
int
runTorch (const Options& o)
{
  const json spec = loadSpec (o);
  torch::set_num_threads (o.threads);
  at::set_num_interop_threads (1);
  const auto t0 = Clock::now ();
  const WeightFile wf = readSafetensors (o.tmp + "/weights.safetensors");
  auto param = [&] (const std::string& name) {
    const WeightRecord* r = wf.find (name);
    if (!r)
      throw InvalidInput ("the weights have no tensor '" + name + "'");
    std::vector<float> v = r->toFloat ();
    return torch::from_blob (v.data (), r->shape, torch::kFloat32).clone ();
  };

  struct TLayer
  {
    std::string type, bottom, top;
    WindowParams win;
    bool relu = false;
    torch::Tensor w, b;
  };
  std::vector<TLayer> layers;
  std::map<std::string, std::vector<std::int64_t>> inputs;
  std::map<std::string, std::size_t> last_use;
  std::set<std::string> consumed;
  for (const auto& lj : spec.at ("layers")) {
    const LayerSpec s = LayerSpec::fromJson (lj);
    if (s.type == "Input") {
      inputs[s.tops.at (0)] = s.params.at ("shape").get<std::vector<std::int64_t>> ();
      continue;
    }
    if (s.bottoms.size () != 1 || s.tops.size () != 1 || inputs.empty ())
      throw InvalidInput ("layer '" + s.name + "': only single-input layers after an Input are interpreted here");
    TLayer t;
    t.type = s.type;
    t.bottom = s.bottoms[0];
    t.top = s.tops[0];
    const int rank = static_cast<int> (inputs.begin ()->second.size ()) - 2;
    if (rank != 3)
      throw InvalidInput ("dss_bench_torch interprets 3D nets only");
    if (s.type == "Conv") {
      t.win = WindowParams::parse (s.params, rank, false, "layer '" + s.name + "': ");
      t.relu = s.params.value ("relu", false);
      t.w = param (s.name + ".weight");
      if (s.params.value ("bias", true))
        t.b = param (s.name + ".bias");
    }
    else if (s.type == "Pool")
      t.win = WindowParams::parse (s.params, rank, true, "layer '" + s.name + "': ");
    else if (s.type != "ReLU")
      throw InvalidInput ("layer '" + s.name + "': type '" + s.type + "' is not interpreted by dss_bench_torch");
    last_use[t.bottom] = layers.size ();
    consumed.insert (t.bottom);
    layers.push_back (std::move (t));
  }
  std::map<std::string, torch::Tensor> blobs;
  for (const auto& kv : inputs) {
    auto v = dss_bench::randomValues (static_cast<std::size_t> (shapeNumel (kv.second)), o.seed);
    blobs[kv.first] = torch::from_blob (v.data (), kv.second, torch::kFloat32).clone ();
  }
  const double setup = seconds (t0, Clock::now ());

  std::map<std::string, torch::Tensor> outputs;
  auto pass = [&] {
    c10::InferenceMode guard;
    std::map<std::string, torch::Tensor> live = blobs;
    for (std::size_t i = 0; i < layers.size (); ++i) {
      const TLayer& l = layers[i];
      const torch::Tensor& x = live.at (l.bottom);
      torch::Tensor y;
      if (l.type == "Conv") {
        y = torch::conv3d (x, l.w, l.b, l.win.stride, l.win.pad);
        if (l.relu)
          y = torch::relu_ (y);
      }
      else if (l.type == "Pool")
        y = torch::max_pool3d (x, l.win.kernel, l.win.stride, l.win.pad);
      else
        y = torch::relu (x);
      live[l.top] = y;
      if (last_use.at (l.bottom) == i && !blobs.count (l.bottom))
        live.erase (l.bottom);
    }
    outputs.clear ();
    for (auto& kv : live)
      if (!consumed.count (kv.first) && !blobs.count (kv.first))
        outputs[kv.first] = kv.second.contiguous ();
  };
  std::vector<double> wall, cpu;
  timePasses (o, "libtorch", pass, wall, cpu);
  WeightFile out;
  for (auto& kv : outputs) {
    const torch::Tensor& t = kv.second;
    std::vector<float> v (t.data_ptr<float> (), t.data_ptr<float> () + t.numel ());
    out.add (WeightRecord::fromFloat (kv.first, t.sizes ().vec (), v, DType::Float32));
  }
  writeSafetensors (o.tmp + "/out_libtorch.safetensors", out);
  writeJson (o.tmp + "/libtorch.json", {{"wall_s", wall},
                                        {"cpu_s", cpu},
                                        {"setup_s", setup},
                                        {"peak_rss_MiB", dss_bench::peakRssMiB ()},
                                        {"version", TORCH_VERSION},
                                        {"mkldnn", at::hasMKLDNN () && at::globalContext ().userEnabledMkldnn ()},
                                        {"threads", at::get_num_threads ()},
                                        {"parallel_info", at::get_parallel_info ()}});
  return 0;
}

// ----------------------------------------------------------------------------------------------------------------
/** Runs \a fn in a child process; returns its exit status (an exception becomes a message and status 1). */
int
inChild (const Options& o, int (*fn) (const Options&), const char* side)
{
  std::fflush (nullptr);
  const pid_t pid = fork ();
  if (pid < 0)
    throw InvalidInput ("fork failed");
  if (pid == 0) {
    int rc = 1;
    try {
      rc = fn (o);
    }
    catch (const std::exception& e) {
      std::fprintf (stderr, "dss_bench_torch: %s side: %s\n", side, e.what ());
    }
    std::fflush (nullptr);
    _exit (rc);
  }
  int status = 0;
  if (waitpid (pid, &status, 0) < 0)
    return 1;
  if (WIFSIGNALED (status)) {
    std::fprintf (stderr, "dss_bench_torch: the %s side died of signal %d\n", side, WTERMSIG (status));
    return 1;
  }
  return WEXITSTATUS (status);
}

double
median (std::vector<double> v)
{
  if (v.empty ())
    return 0;
  std::sort (v.begin (), v.end ());
  const std::size_t n = v.size ();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double
medianOf (const json& side, const char* key)
{
  return median (side.at (key).get<std::vector<double>> ());
}

} // namespace

int
main (int argc, char** argv)
{
  Options o;
  o.model = dss_bench::rpnPaperSpec ();
  CLI::App app{"dss_bench_torch: the paper's RPN forward on pcl_dss's CPU backend (oneDNN) and on libtorch (CPU), "
               "side by side with the same weights and input. Checks that the outputs agree; reports wall and CPU "
               "time per pass and each side's peak resident memory. Exit status 2 when the outputs disagree."};
  app.add_option ("--model", o.model, "net spec (3D; Input, Conv, Pool, ReLU layers)")
      ->check (CLI::ExistingFile)
      ->capture_default_str ();
  app.add_option ("--output", o.output, "also write the results as JSON to this file");
  app.add_option ("--device", o.device, "cpu (the only one compared here)")
      ->check (CLI::IsMember ({"cpu"}))
      ->capture_default_str ();
  app.add_option ("--threads", o.threads, "intra-op threads of each side")->check (CLI::Range (1, 1024))->capture_default_str ();
  app.add_option ("--seed", o.seed, "seed of the weights and the input")->capture_default_str ();
  app.add_option ("--iterations", o.iterations, "timed passes per side")->check (CLI::Range (1, 1000))->capture_default_str ();
  app.add_option ("--warmup", o.warmup, "untimed passes before them")->check (CLI::Range (0, 1000))->capture_default_str ();
  app.add_option ("--shape", o.shape, "input D H W instead of the spec's (e.g. 64 64 32 for a quick check)")
      ->expected (3)
      ->check (CLI::Range (std::int64_t{1}, std::int64_t{4096}));
  app.add_option ("--tolerance", o.tolerance, "largest accepted max|pcl_dss - libtorch| / max|libtorch| per output")
      ->capture_default_str ();
  app.add_flag ("--quiet", o.quiet, "no progress lines");
  CLI11_PARSE (app, argc, argv);

  char tmpl[] = "/tmp/dss_bench_torch.XXXXXX";
  if (!mkdtemp (tmpl)) {
    std::fprintf (stderr, "dss_bench_torch: cannot create a temporary folder in /tmp\n");
    return 1;
  }
  o.tmp = tmpl;
  int rc = 0;
  try {
    if (inChild (o, runOurs, "pcl_dss") != 0 || inChild (o, runTorch, "libtorch") != 0)
      throw InvalidInput ("a side failed (see above)");
    const json ours = readJson (o.tmp + "/pcl_dss.json"), theirs = readJson (o.tmp + "/libtorch.json");
    const WeightFile a = readSafetensors (o.tmp + "/out_pcl_dss.safetensors");
    const WeightFile b = readSafetensors (o.tmp + "/out_libtorch.safetensors");
    json cmp = json::object ();
    bool agree = a.tensors.size () == b.tensors.size ();
    for (const auto& ra : a.tensors) {
      const WeightRecord* rb = b.find (ra.name);
      if (!rb || rb->shape != ra.shape) {
        cmp[ra.name] = "missing or of another shape in the libtorch output";
        agree = false;
        continue;
      }
      const auto va = ra.toFloat (), vb = rb->toFloat ();
      double maxdiff = 0, maxref = 0;
      for (std::size_t i = 0; i < va.size (); ++i) {
        maxdiff = std::max (maxdiff, std::abs (static_cast<double> (va[i]) - vb[i]));
        maxref = std::max (maxref, std::abs (static_cast<double> (vb[i])));
      }
      const double rel = maxref > 0 ? maxdiff / maxref : maxdiff;
      agree = agree && std::isfinite (rel) && rel <= o.tolerance;
      cmp[ra.name] = {{"max_abs_diff", maxdiff}, {"max_abs_libtorch", maxref}, {"rel", rel}};
    }
    const double gflop = ours.at ("gflop").get<double> ();
    const double wo = medianOf (ours, "wall_s"), wt = medianOf (theirs, "wall_s");
    const double co = medianOf (ours, "cpu_s"), ct = medianOf (theirs, "cpu_s");
    std::printf ("RPN forward (%s, %.0f GFLOP), %d threads each, median of %d pass(es) after %d warm-up\n",
                 o.model.c_str (), gflop, o.threads, o.iterations, o.warmup);
    const std::string torch_name = "libtorch " + theirs.at ("version").get<std::string> () +
                                   (theirs.at ("mkldnn").get<bool> () ? " (mkldnn)" : "");
    std::printf ("  %-30s %8.2f s wall %8.2f s cpu   peak RSS %7.0f MiB   %5.0f GFLOP/s\n",
                 ours.at ("backend").get<std::string> ().c_str (), wo, co, ours.at ("peak_rss_MiB").get<double> (),
                 gflop / wo);
    std::printf ("  %-30s %8.2f s wall %8.2f s cpu   peak RSS %7.0f MiB   %5.0f GFLOP/s\n", torch_name.c_str (), wt,
                 ct, theirs.at ("peak_rss_MiB").get<double> (), gflop / wt);
    std::printf ("  pcl_dss is %.2fx faster (wall), %.2fx (cpu); outputs %s (tolerance %.0e):", wt / wo, ct / co,
                 agree ? "agree" : "DISAGREE", o.tolerance);
    for (auto& kv : cmp.items ())
      if (kv.value ().is_object ())
        std::printf (" %s %.1e", kv.key ().c_str (), kv.value ().at ("rel").get<double> ());
    std::printf ("\n");
    if (!o.output.empty ())
      writeJson (o.output, {{"pcl_dss", ours},
                            {"libtorch", theirs},
                            {"median_wall_s", {{"pcl_dss", wo}, {"libtorch", wt}}},
                            {"median_cpu_s", {{"pcl_dss", co}, {"libtorch", ct}}},
                            {"outputs", cmp},
                            {"agree", agree},
                            {"threads", o.threads},
                            {"model", o.model}});
    if (!agree) {
      std::fprintf (stderr, "dss_bench_torch: the outputs of the two sides disagree\n");
      rc = 2;
    }
  }
  catch (const std::exception& e) {
    std::fprintf (stderr, "dss_bench_torch: %s\n", e.what ());
    rc = 1;
  }
  for (const char* f : {"weights.safetensors", "out_pcl_dss.safetensors", "out_libtorch.safetensors", "pcl_dss.json",
                        "libtorch.json"})
    std::remove ((o.tmp + "/" + f).c_str ());
  rmdir (o.tmp.c_str ());
  return rc;
}
