/*
 * pcl_dss: dss_train's options and chunk settings shared by `rpn` and `orn` (training_run.h).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "training_run.h"

#include <thread>

namespace dss_train {

std::string
TrainArgs::checkpointPath () const
{
  return checkpoint.empty () ? model_out + ".checkpoint.safetensors" : checkpoint;
}

std::string
TrainArgs::logPath () const
{
  return log.empty () ? model_out + ".log.jsonl" : log;
}

int
TrainArgs::dataThreads () const
{
  const int hw = static_cast<int> (std::max (1u, std::thread::hardware_concurrency ()));
  return threads > 0 ? threads : std::max (1, hw - 1);
}

int
TrainArgs::queueCapacity () const
{
  return queue > 0 ? queue : 2 * dataThreads () + 2 * batch;
}

std::int64_t
TrainArgs::lrStep () const
{
  return lr_step > 0 ? lr_step : std::max<std::int64_t> (1, iterations * 2 / 3);
}

pcl::dss::DType
TrainArgs::storageType () const
{
  return storageTypeOf (storage);
}

pcl::dss::TSDFDevice
TrainArgs::deviceType () const
{
  return deviceTypeOf (device);
}

pcl::dss::DType
storageTypeOf (const std::string& storage)
{
  using pcl::dss::DType;
  return storage == "float32" ? DType::Float32 : storage == "bfloat16" ? DType::BFloat16 : DType::Float16;
}

pcl::dss::TSDFDevice
deviceTypeOf (const std::string& device)
{
  return device == "cuda" ? pcl::dss::TSDFDevice::CUDA : pcl::dss::TSDFDevice::CPU;
}

void
addTrainOptions (CLI::App* c, TrainArgs& a, const std::string& spec_help, const std::vector<std::string>& encodings)
{
  c->add_option ("--synthetic", a.synthetic, "number of synthetic training scenes (scenes 0 .. N-1 of --seed)")
      ->required ()
      ->check (CLI::PositiveNumber);
  c->add_option ("--seed", a.seed, "seed of the scenes, the weights, the image order and the sampling");
  c->add_option ("--model-out", a.model_out, "model folder to write (model.json, spec.json, weights, log)")
      ->required ();
  c->add_option ("--spec", a.spec, "net spec (" + spec_help + ")")->check (CLI::ExistingFile)->capture_default_str ();
  c->add_option ("--iterations", a.iterations, "iterations to reach (counting those of --resume)")
      ->check (CLI::PositiveNumber)
      ->capture_default_str ();
  c->add_option ("--resume", a.resume, "checkpoint to continue from")->check (CLI::ExistingFile);
  c->add_option ("--checkpoint", a.checkpoint, "checkpoint file to write (default <model-out>.checkpoint.safetensors)");
  c->add_option ("--log", a.log, "JSON-lines log (default <model-out>.log.jsonl)");
  c->add_option ("--checkpoint-every", a.checkpoint_every, "iterations between checkpoints (0: only at the end)")
      ->check (CLI::NonNegativeNumber)
      ->capture_default_str ();
  c->add_option ("--max-minutes", a.max_minutes, "stop (and checkpoint) after this many minutes (0: no limit)")
      ->check (CLI::NonNegativeNumber);
  c->add_option ("--device", a.device, "where the nets and the TSDF run")
      ->check (CLI::IsMember ({"cpu", "cuda"}))
      ->capture_default_str ();
  c->add_option ("--storage", a.storage, "activation storage on CUDA")
      ->check (CLI::IsMember ({"float32", "float16", "bfloat16"}))
      ->capture_default_str ();
  c->add_option ("--threads", a.threads, "CPU threads preparing images (default: cores - 1)")
      ->check (CLI::NonNegativeNumber);
  c->add_option ("--net-threads", a.net_threads, "threads of the CPU backend (default: all cores)")
      ->check (CLI::NonNegativeNumber);
  c->add_option ("--queue", a.queue, "images prepared ahead (default 2 x threads + 2 x batch)")
      ->check (CLI::NonNegativeNumber);
  c->add_option ("--batch", a.batch, "images a batch")->check (CLI::PositiveNumber)->capture_default_str ();
  c->add_option ("--lr", a.lr, "base learning rate")->check (CLI::PositiveNumber)->capture_default_str ();
  c->add_option ("--lr-step", a.lr_step, "iterations between x0.1 steps (default: 2/3 of --iterations)")
      ->check (CLI::NonNegativeNumber);
  c->add_option ("--encoding", a.encoding, "TSDF encoding")->check (CLI::IsMember (encodings))->capture_default_str ();
  c->add_option ("--image-scale", a.image_scale, "image scale of the synthetic scenes (1 = sensor size)")
      ->check (CLI::Range (0.1f, 2.f))
      ->capture_default_str ();
  c->add_option ("--progress-seconds", a.progress_seconds, "seconds between progress lines")
      ->check (CLI::NonNegativeNumber);
  c->add_flag ("-q,--quiet", a.quiet, "no progress lines");
}

ChunkSettings
chunkSettings (const TrainArgs& a, const std::string& tool, const std::string& command)
{
  ChunkSettings cs;
  cs.tool = tool;
  cs.model_out = a.model_out;
  cs.checkpoint = a.checkpointPath ();
  cs.resume = a.resume;
  cs.log = a.logPath ();
  cs.command = command;
  cs.iterations = a.iterations;
  cs.checkpoint_every = a.checkpoint_every;
  cs.max_minutes = a.max_minutes;
  cs.progress_seconds = a.progress_seconds;
  cs.quiet = a.quiet;
  if (a.resume.empty ())
    pcl::dss::atomicWriteString (cs.log, ""); // a fresh run starts a fresh log
  return cs;
}

} // namespace dss_train
