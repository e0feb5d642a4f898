#include "tracks/track.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <system_error>
#include <utility>

#include "core/error.h"

namespace hindsight::tracks {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Relative tolerance of the uniform time grid.
constexpr double kGridToleranceS = 1e-6;

bool ParseFinite(std::string_view s, double* out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*out);
}

// A non-negative integer, written "17" or "17.0" (ETH/UCY writes ids as floats).
bool ParseIndex(std::string_view s, std::int64_t* out) {
  double v = 0.0;
  if (!ParseFinite(s, &v) || v < 0.0 || v > 9.0e15 || v != std::floor(v)) return false;
  *out = static_cast<std::int64_t>(v);
  return true;
}

// One data row of any of the three formats.
struct Row {
  std::int64_t agent = 0;
  std::int64_t frame = 0;
  Point2 position_m;
  double heading_rad = kNaN;
  double speed_mps = kNaN;
  int line = 0;
};

// Reads the lines of `path` (a trailing '\r' removed), or throws IoError.
std::vector<std::string> ReadLines(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    ThrowIo("cannot read track file {}: it is a directory", path.string());
  std::ifstream in(path);
  if (!in) ThrowIo("cannot open track file {}: {}", path.string(), std::strerror(errno));
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
  }
  if (in.bad()) ThrowIo("cannot read track file {}", path.string());
  return lines;
}

bool IsBlank(std::string_view line) {
  return line.find_first_not_of(" \t") == std::string_view::npos;
}

std::vector<std::string_view> SplitOn(std::string_view line, char sep) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = line.find(sep, begin);
    std::string_view f = line.substr(begin, end == std::string_view::npos ? end : end - begin);
    // Tolerate spaces around a CSV field.
    const std::size_t a = f.find_first_not_of(' ');
    f = a == std::string_view::npos ? std::string_view()
                                    : f.substr(a, f.find_last_not_of(' ') - a + 1);
    fields.push_back(f);
    if (end == std::string_view::npos) break;
    begin = end + 1;
  }
  return fields;
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (true) {
    i = line.find_first_not_of(" \t", i);
    if (i == std::string_view::npos) break;
    const std::size_t end = line.find_first_of(" \t", i);
    fields.push_back(line.substr(i, end == std::string_view::npos ? end : end - i));
    if (end == std::string_view::npos) break;
    i = end;
  }
  return fields;
}

// Groups rows by agent, sorts by frame and lays each agent out on its grid of
// frames first, first + step, ..., last.
std::vector<Track> BuildTracks(std::vector<Row> rows, const std::string& file, TrackSource source,
                               double rate_hz, std::int64_t frame_step, double frame_s,
                               bool has_heading_and_speed) {
  if (rows.empty()) ThrowInvalid("{}: no data rows: not a track file", file);
  std::map<std::int64_t, std::vector<Row>> by_agent;
  for (Row& r : rows) by_agent[r.agent].push_back(r);
  std::vector<Track> tracks;
  tracks.reserve(by_agent.size());
  for (auto& [agent, agent_rows] : by_agent) {
    std::stable_sort(agent_rows.begin(), agent_rows.end(),
                     [](const Row& a, const Row& b) { return a.frame < b.frame; });
    const Row& first = agent_rows.front();
    for (std::size_t i = 1; i < agent_rows.size(); ++i) {
      const Row& r = agent_rows[i];
      if (r.frame == agent_rows[i - 1].frame)
        ThrowInvalid("{}:{}: agent {} frame {} repeats line {}", file, r.line, agent, r.frame,
                     agent_rows[i - 1].line);
      if ((r.frame - first.frame) % frame_step != 0)
        ThrowInvalid(
            "{}:{}: agent {} frame {}: frame ids must step by {} (the agent's first frame is {} at "
            "line {})",
            file, r.line, agent, r.frame, frame_step, first.frame, first.line);
    }
    const std::int64_t span = (agent_rows.back().frame - first.frame) / frame_step;
    if (span >= static_cast<std::int64_t>(kMaxTrackSamples))
      ThrowInvalid(
          "{}:{}: agent {} frame {}: the track would span {} samples from frame {} (line {}): at "
          "most {} a track",
          file, agent_rows.back().line, agent, agent_rows.back().frame, span + 1, first.frame,
          first.line, kMaxTrackSamples);
    const auto n = static_cast<std::size_t>(span) + 1;
    Track t;
    t.id = std::to_string(agent);
    t.source_file = file;
    t.source = source;
    t.frame_rate_hz = rate_hz;
    t.time_s.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      t.time_s[i] =
          static_cast<double>(first.frame + static_cast<std::int64_t>(i) * frame_step) * frame_s;
    t.position_m.assign(n, Point2{kNaN, kNaN});
    t.observed.assign(n, false);
    t.interpolated.assign(n, false);
    if (has_heading_and_speed) {
      t.heading_rad.assign(n, kNaN);
      t.speed_mps.assign(n, kNaN);
    }
    for (const Row& r : agent_rows) {
      const auto i = static_cast<std::size_t>((r.frame - first.frame) / frame_step);
      t.position_m[i] = r.position_m;
      t.observed[i] = true;
      if (has_heading_and_speed) {
        t.heading_rad[i] = r.heading_rad;
        t.speed_mps[i] = r.speed_mps;
      }
    }
    HINDSIGHT_CHECK(t.Validate().empty());
    tracks.push_back(std::move(t));
  }
  return tracks;
}

// The CITR CSV layout of one of the two file kinds.
struct CitrLayout {
  const char* label;     // required value of the label column
  const char* column_a;  // fifth value column (vx_est / psi_est)
  const char* column_b;  // sixth value column (vy_est / vel_est)
  TrackSource source;
  bool velocity_columns;  // a/b are vx, vy (else heading, speed)
};

std::vector<Track> LoadCitr(const std::filesystem::path& path, const CitrLayout& layout) {
  const std::string file = path.string();
  const std::vector<std::string> lines = ReadLines(path);
  std::size_t header_index = 0;
  while (header_index < lines.size() && IsBlank(lines[header_index])) ++header_index;
  if (header_index == lines.size()) ThrowInvalid("{}: empty file: expected a CSV header", file);
  const std::vector<std::string_view> header = SplitOn(lines[header_index], ',');
  const char* names[] = {"id",    "frame",         "label",        "x_est",
                         "y_est", layout.column_a, layout.column_b};
  std::size_t col[7];
  for (int k = 0; k < 7; ++k) {
    const auto it = std::find(header.begin(), header.end(), std::string_view(names[k]));
    if (it == header.end())
      ThrowInvalid("{}:{}: missing column \"{}\" (header \"{}\"; expected {},{},{},{},{},{},{})",
                   file, header_index + 1, names[k], lines[header_index], names[0], names[1],
                   names[2], names[3], names[4], names[5], names[6]);
    col[k] = static_cast<std::size_t>(it - header.begin());
  }
  std::vector<Row> rows;
  for (std::size_t li = header_index + 1; li < lines.size(); ++li) {
    if (IsBlank(lines[li])) continue;
    const int line = static_cast<int>(li) + 1;
    const std::vector<std::string_view> f = SplitOn(lines[li], ',');
    if (f.size() != header.size())
      ThrowInvalid("{}:{}: {} fields, the header has {}", file, line, f.size(), header.size());
    Row r;
    r.line = line;
    if (!ParseIndex(f[col[0]], &r.agent))
      ThrowInvalid("{}:{}: field \"id\" = \"{}\": not a non-negative integer", file, line,
                   f[col[0]]);
    if (!ParseIndex(f[col[1]], &r.frame))
      ThrowInvalid("{}:{}: field \"frame\" = \"{}\": not a non-negative integer", file, line,
                   f[col[1]]);
    if (f[col[2]] != layout.label)
      ThrowInvalid("{}:{}: field \"label\" = \"{}\": expected \"{}\"", file, line, f[col[2]],
                   layout.label);
    double v[4];
    for (int k = 0; k < 4; ++k)
      if (!ParseFinite(f[col[3 + k]], &v[k]))
        ThrowInvalid("{}:{}: field \"{}\" = \"{}\": not a finite number", file, line, names[3 + k],
                     f[col[3 + k]]);
    r.position_m = {v[0], v[1]};
    if (layout.velocity_columns) {
      r.heading_rad = std::atan2(v[3], v[2]);
      r.speed_mps = std::hypot(v[2], v[3]);
    } else {
      r.heading_rad = v[2];
      r.speed_mps = v[3];
    }
    rows.push_back(r);
  }
  return BuildTracks(std::move(rows), file, layout.source, kCitrFrameRateHz, 1,
                     1.0 / kCitrFrameRateHz, true);
}

}  // namespace

std::string_view ToString(TrackSource source) {
  switch (source) {
    case TrackSource::kCitrPedestrian:
      return "citr_pedestrian";
    case TrackSource::kCitrVehicle:
      return "citr_vehicle";
    case TrackSource::kEthUcy:
      return "eth_ucy";
    case TrackSource::kUser:
      return "user";
  }
  return "unknown";
}

std::size_t Track::num_observed() const {
  return static_cast<std::size_t>(std::count(observed.begin(), observed.end(), true));
}

double Track::duration_s() const { return time_s.empty() ? 0.0 : time_s.back() - time_s.front(); }

std::string Track::Describe() const {
  if (source_file.empty()) return fmt::format("track {}", id);
  return fmt::format("track {} of {}", id, source_file);
}

std::string Track::Validate() const {
  const std::size_t n = size();
  if (!(frame_rate_hz > 0.0) || !std::isfinite(frame_rate_hz))
    return fmt::format("{}: frame_rate_hz = {}: must be a finite number > 0", Describe(),
                       frame_rate_hz);
  if (n == 0) return fmt::format("{}: no samples", Describe());
  if (position_m.size() != n || observed.size() != n || interpolated.size() != n)
    return fmt::format(
        "{}: {} times but {} positions, {} observed flags, {} interpolated flags: sizes must match",
        Describe(), n, position_m.size(), observed.size(), interpolated.size());
  if ((!heading_rad.empty() && heading_rad.size() != n) ||
      (!speed_mps.empty() && speed_mps.size() != n))
    return fmt::format("{}: {} samples but {} headings and {} speeds: must be 0 or {}", Describe(),
                       n, heading_rad.size(), speed_mps.size(), n);
  if (!std::isfinite(time_s[0]))
    return fmt::format("{}: time_s[0] = {}: must be finite", Describe(), time_s[0]);
  for (std::size_t i = 0; i < n; ++i) {
    const double expected = time_s[0] + static_cast<double>(i) / frame_rate_hz;
    if (!(std::abs(time_s[i] - expected) <= kGridToleranceS * std::max(1.0, std::abs(expected))))
      return fmt::format("{}: time_s[{}] = {}: expected {} on the uniform {} Hz grid", Describe(),
                         i, time_s[i], expected, frame_rate_hz);
    if (observed[i] && (!std::isfinite(position_m[i].x_m) || !std::isfinite(position_m[i].y_m)))
      return fmt::format("{}: sample {} is observed but its position ({}, {}) is not finite",
                         Describe(), i, position_m[i].x_m, position_m[i].y_m);
    if (!observed[i] && interpolated[i])
      return fmt::format("{}: sample {} is interpolated but not observed", Describe(), i);
  }
  if (!observed.front() || !observed.back())
    return fmt::format("{}: the first and last samples must be observed", Describe());
  return "";
}

Track Track::FromSamples(std::string id, double frame_rate_hz, double start_time_s,
                         const std::vector<Point2>& positions_m,
                         const std::vector<bool>& observed) {
  Track t;
  t.id = std::move(id);
  t.source = TrackSource::kUser;
  t.frame_rate_hz = frame_rate_hz;
  const std::size_t n = positions_m.size();
  if (!observed.empty() && observed.size() != n)
    ThrowInvalid("{}: {} positions but {} observed flags: sizes must match", t.Describe(), n,
                 observed.size());
  t.time_s.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    t.time_s[i] = start_time_s + static_cast<double>(i) / frame_rate_hz;
  t.observed = observed.empty() ? std::vector<bool>(n, true) : observed;
  t.interpolated.assign(n, false);
  t.position_m.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    t.position_m[i] = t.observed[i] ? positions_m[i] : Point2{kNaN, kNaN};
  if (std::string error = t.Validate(); !error.empty()) throw InvalidInput(error);
  return t;
}

std::vector<Track> LoadCitrPedestrians(const std::filesystem::path& path) {
  return LoadCitr(path, {"ped", "vx_est", "vy_est", TrackSource::kCitrPedestrian, true});
}

std::vector<Track> LoadCitrVehicle(const std::filesystem::path& path) {
  return LoadCitr(path, {"veh", "psi_est", "vel_est", TrackSource::kCitrVehicle, false});
}

std::vector<Track> LoadEthUcy(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::vector<std::string> lines = ReadLines(path);
  std::vector<Row> rows;
  static constexpr const char* kNames[] = {"frame", "agent_id", "x", "y"};
  for (std::size_t li = 0; li < lines.size(); ++li) {
    if (IsBlank(lines[li])) continue;
    const int line = static_cast<int>(li) + 1;
    const std::vector<std::string_view> f = SplitWhitespace(lines[li]);
    if (f.size() != 4)
      ThrowInvalid("{}:{}: {} fields: expected 4 (frame agent_id x y, tab-separated)", file, line,
                   f.size());
    Row r;
    r.line = line;
    if (!ParseIndex(f[0], &r.frame))
      ThrowInvalid("{}:{}: field \"{}\" = \"{}\": not a non-negative integer", file, line,
                   kNames[0], f[0]);
    if (!ParseIndex(f[1], &r.agent))
      ThrowInvalid("{}:{}: field \"{}\" = \"{}\": not a non-negative integer", file, line,
                   kNames[1], f[1]);
    double xy[2];
    for (int k = 0; k < 2; ++k)
      if (!ParseFinite(f[2 + k], &xy[k]))
        ThrowInvalid("{}:{}: field \"{}\" = \"{}\": not a finite number", file, line, kNames[2 + k],
                     f[2 + k]);
    r.position_m = {xy[0], xy[1]};
    rows.push_back(r);
  }
  return BuildTracks(std::move(rows), file, TrackSource::kEthUcy, 1.0 / kEthUcyStepS,
                     kEthUcyFrameStep, kEthUcyStepS / kEthUcyFrameStep, false);
}

}  // namespace hindsight::tracks
