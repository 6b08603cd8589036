/*
 * pcl_dss: Blob, LayerSpec and window-parameter parsing.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/layer.h>

namespace pcl {
namespace dss {

void
Blob::reshape (const Shape& shape, bool with_diff)
{
  data.resize (shape);
  if (with_diff)
    diff.resize (shape, data.dtype (), data.device ());
  else {
    diff.release ();
    diff.resize ({}, data.dtype (), data.device ());
  }
}

namespace {
std::vector<std::string>
stringList (const nlohmann::json& j, const char* key, const std::string& where)
{
  std::vector<std::string> out;
  if (!j.contains (key))
    return out;
  const auto& v = j.at (key);
  if (v.is_string ()) {
    out.push_back (v.get<std::string> ());
    return out;
  }
  if (!v.is_array ())
    throw InvalidInput (where + std::string ("\"") + key + "\" must be an array of blob names");
  for (const auto& e : v) {
    if (!e.is_string () || e.get<std::string> ().empty ())
      throw InvalidInput (where + std::string ("\"") + key + "\" must hold non-empty strings");
    out.push_back (e.get<std::string> ());
  }
  return out;
}
} // namespace

LayerSpec
LayerSpec::fromJson (const nlohmann::json& j)
{
  const std::string fn = "pcl::dss::LayerSpec::fromJson";
  if (!j.is_object ())
    DSS_THROW (InvalidInput, fn, "a layer entry is not a JSON object");
  LayerSpec s;
  if (!j.contains ("name") || !j.at ("name").is_string () || j.at ("name").get<std::string> ().empty ())
    DSS_THROW (InvalidInput, fn, "a layer has no \"name\" string");
  s.name = j.at ("name").get<std::string> ();
  if (!j.contains ("type") || !j.at ("type").is_string ())
    DSS_THROW (InvalidInput, "pcl::dss::LayerSpec::fromJson", "layer '" + s.name + "' has no \"type\" string");
  s.type = j.at ("type").get<std::string> ();
  const std::string w = "[" + fn + "] layer '" + s.name + "' (" + s.type + "): ";
  s.bottoms = stringList (j, "bottoms", w);
  s.tops = stringList (j, "tops", w);
  if (j.contains ("params")) {
    if (!j.at ("params").is_object ())
      throw InvalidInput (w + "\"params\" must be an object");
    s.params = j.at ("params");
  }
  return s;
}

nlohmann::json
LayerSpec::toJson () const
{
  nlohmann::json j;
  j["name"] = name;
  j["type"] = type;
  j["bottoms"] = bottoms;
  j["tops"] = tops;
  j["params"] = params;
  return j;
}

std::string
Layer::where (const char* fn) const
{
  return std::string ("[pcl::dss::") + fn + "] layer '" + spec_.name + "' (" + spec_.type + "): ";
}

namespace {
std::vector<std::int64_t>
perAxis (const nlohmann::json& p, const char* key, std::size_t n, std::int64_t dflt, std::int64_t minv,
         const std::string& where)
{
  std::vector<std::int64_t> out (n, dflt);
  if (!p.contains (key))
    return out;
  const auto& v = p.at (key);
  if (v.is_number_integer ()) {
    std::fill (out.begin (), out.end (), v.get<std::int64_t> ());
  }
  else if (v.is_array () && v.size () == n) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!v[i].is_number_integer ())
        throw InvalidInput (where + std::string ("\"") + key + "\" must hold integers");
      out[i] = v[i].get<std::int64_t> ();
    }
  }
  else
    throw InvalidInput (where +
               std::string ("\"") + key + "\" must be an integer or an array of " + std::to_string (n) + " integers");
  for (auto x : out)
    if (x < minv || x > (1 << 20))
      throw InvalidInput (where + std::string ("\"") + key + "\" out of range: " + std::to_string (x));
  return out;
}
} // namespace

WindowParams
WindowParams::parse (const nlohmann::json& p, int spatial_rank, bool default_stride_is_kernel,
                     const std::string& where)
{
  if (!p.contains ("kernel"))
    throw InvalidInput (where + "missing \"kernel\"");
  std::size_t n = static_cast<std::size_t> (spatial_rank);
  if (p.at ("kernel").is_array ())
    n = p.at ("kernel").size ();
  if (n != 2 && n != 3)
    throw InvalidInput (where + "only 2D and 3D windows are supported (kernel rank " + std::to_string (n) + ")");
  WindowParams w;
  w.kernel = perAxis (p, "kernel", n, 1, 1, where);
  w.stride = default_stride_is_kernel ? perAxis (p, "stride", n, 0, 1, where) : perAxis (p, "stride", n, 1, 1, where);
  if (default_stride_is_kernel && !p.contains ("stride"))
    w.stride = w.kernel;
  w.pad = perAxis (p, "pad", n, 0, 0, where);
  return w;
}

} // namespace dss
} // namespace pcl
