#include "distributed/wire.h"

#include <bit>
#include <cstring>

#include "core/error.h"

namespace hindsight {

static_assert(std::endian::native == std::endian::little,
              "the rank-to-rank wire format is written for little-endian machines");

void WireWriter::U64(std::uint64_t v) {
  char b[8];
  std::memcpy(b, &v, 8);
  bytes_.append(b, 8);
}

void WireWriter::F64(double v) { U64(std::bit_cast<std::uint64_t>(v)); }

void WireWriter::Text(std::string_view s) {
  U64(s.size());
  bytes_.append(s);
}

void WireWriter::F64s(std::span<const double> v) {
  U64(v.size());
  if (!v.empty())  // an empty span's data() may be null
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

void WireReader::Need(std::size_t n) const {
  if (bytes_.size() - at_ < n) ThrowInvalid("{}: message truncated", what_);
}

std::uint64_t WireReader::U64() {
  Need(8);
  std::uint64_t v;
  std::memcpy(&v, bytes_.data() + at_, 8);
  at_ += 8;
  return v;
}

double WireReader::F64() { return std::bit_cast<double>(U64()); }

std::size_t WireReader::Count(std::size_t min_item_bytes) {
  const std::uint64_t n = U64();
  if (min_item_bytes > 0 && n > (bytes_.size() - at_) / min_item_bytes)
    ThrowInvalid("{}: message truncated", what_);
  return static_cast<std::size_t>(n);
}

std::string WireReader::Text() {
  const std::size_t n = Count(1);
  std::string s(bytes_.substr(at_, n));
  at_ += n;
  return s;
}

std::vector<double> WireReader::F64s() {
  const std::size_t n = Count(sizeof(double));
  std::vector<double> v(n);
  if (n > 0) std::memcpy(v.data(), bytes_.data() + at_, n * sizeof(double));
  at_ += n * sizeof(double);
  return v;
}

void WireReader::Finish() const {
  if (at_ != bytes_.size())
    ThrowInvalid("{}: message has {} bytes left over", what_, bytes_.size() - at_);
}

namespace {

void WriteState(const State& s, WireWriter* out) {
  out->F64(s.x_m), out->F64(s.y_m), out->F64(s.heading_rad), out->F64(s.speed_mps);
}

State ReadState(WireReader* in) {
  State s;
  s.x_m = in->F64(), s.y_m = in->F64(), s.heading_rad = in->F64(), s.speed_mps = in->F64();
  return s;
}

void WriteOptionalText(const std::optional<std::string>& s, WireWriter* out) {
  out->U64(s.has_value());
  if (s) out->Text(*s);
}

std::optional<std::string> ReadOptionalText(WireReader* in) {
  if (in->U64() == 0) return std::nullopt;
  return in->Text();
}

}  // namespace

void WriteDeployment(const Deployment& d, WireWriter* out) {
  out->Text(d.scene);
  out->F64(d.dt_s);
  out->I64(d.seed);
  out->U64(d.map.lanes.size());
  for (const Lane& l : d.map.lanes) {
    out->Text(l.id);
    out->U64(l.centerline.size());
    for (const Point2& p : l.centerline) out->F64(p.x_m), out->F64(p.y_m);
    out->F64(l.width_m);
    WriteOptionalText(l.left, out);
    WriteOptionalText(l.right, out);
    out->U64(l.successors.size());
    for (const std::string& s : l.successors) out->Text(s);
    out->U64(l.speed_limit_mps.has_value());
    if (l.speed_limit_mps) out->F64(*l.speed_limit_mps);
  }
  out->U64(d.agents.size());
  for (const Agent& a : d.agents) {
    out->Text(a.id);
    out->Text(a.type);
    out->F64(a.size.length_m), out->F64(a.size.width_m);
    out->U64(a.is_ego);
    out->U64(a.rows.size());
    for (std::size_t r = 0; r < a.rows.size(); ++r) {
      WriteState(a.rows[r], out);
      out->U64(a.observed[r]);
    }
  }
  out->Text(d.reward.name);
  out->U64(d.reward.params.size());
  for (const auto& [name, value] : d.reward.params) out->Text(name), out->F64(value);
  out->U64(d.replans.size());
  for (const Replan& r : d.replans) {
    out->I64(r.step);
    out->I64(r.num_candidates), out->I64(r.horizon), out->I64(r.executed);
    out->U64(r.candidates.size());
    for (const State& s : r.candidates) WriteState(s, out);
    out->U64(r.predictions.size());
    for (const HumanPrediction& p : r.predictions) {
      out->I64(p.agent), out->I64(p.num_modes), out->I64(p.horizon);
      out->F64s(p.probs);
      out->U64(p.modes.size());
      for (const Point2& m : p.modes) out->F64(m.x_m), out->F64(m.y_m);
    }
    out->U64(r.predicted_rewards.has_value());
    if (r.predicted_rewards) out->F64s(*r.predicted_rewards);
  }
  out->U64(d.closed_loop.size());
  for (const auto& [name, value] : d.closed_loop) out->Text(name), out->F64(value);
  out->U64(d.provenance.size());
  for (const auto& [key, value] : d.provenance) out->Text(key), out->Text(value);
}

Deployment ReadDeployment(WireReader* in) {
  Deployment d;
  d.scene = in->Text();
  d.dt_s = in->F64();
  d.seed = in->I64();
  d.map.lanes.resize(in->Count(8));
  for (Lane& l : d.map.lanes) {
    l.id = in->Text();
    l.centerline.resize(in->Count(16));
    for (Point2& p : l.centerline) p.x_m = in->F64(), p.y_m = in->F64();
    l.width_m = in->F64();
    l.left = ReadOptionalText(in);
    l.right = ReadOptionalText(in);
    l.successors.resize(in->Count(8));
    for (std::string& s : l.successors) s = in->Text();
    if (in->U64() != 0) l.speed_limit_mps = in->F64();
  }
  d.agents.resize(in->Count(8));
  for (Agent& a : d.agents) {
    a.id = in->Text();
    a.type = in->Text();
    a.size.length_m = in->F64(), a.size.width_m = in->F64();
    a.is_ego = in->U64() != 0;
    const std::size_t rows = in->Count(40);
    a.rows.resize(rows);
    a.observed.resize(rows);
    for (std::size_t r = 0; r < rows; ++r) {
      a.rows[r] = ReadState(in);
      a.observed[r] = static_cast<std::uint8_t>(in->U64());
    }
  }
  d.reward.name = in->Text();
  d.reward.params.resize(in->Count(16));
  for (auto& [name, value] : d.reward.params) name = in->Text(), value = in->F64();
  d.replans.resize(in->Count(8));
  for (Replan& r : d.replans) {
    r.step = in->I64();
    r.num_candidates = static_cast<int>(in->I64());
    r.horizon = static_cast<int>(in->I64());
    r.executed = static_cast<int>(in->I64());
    r.candidates.resize(in->Count(32));
    for (State& s : r.candidates) s = ReadState(in);
    r.predictions.resize(in->Count(8));
    for (HumanPrediction& p : r.predictions) {
      p.agent = static_cast<int>(in->I64());
      p.num_modes = static_cast<int>(in->I64());
      p.horizon = static_cast<int>(in->I64());
      p.probs = in->F64s();
      p.modes.resize(in->Count(16));
      for (Point2& m : p.modes) m.x_m = in->F64(), m.y_m = in->F64();
    }
    if (in->U64() != 0) r.predicted_rewards = in->F64s();
  }
  d.closed_loop.resize(in->Count(16));
  for (auto& [name, value] : d.closed_loop) name = in->Text(), value = in->F64();
  d.provenance.resize(in->Count(16));
  for (auto& [key, value] : d.provenance) key = in->Text(), value = in->Text();
  return d;
}

}  // namespace hindsight
