#include "driving/io/store.h"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>

#include "core/error.h"
#include "driving/io/scene_rules.h"

namespace hindsight {

// Arrays go to BLOBs by memcpy: the in-memory layout must be the file layout.
static_assert(std::endian::native == std::endian::little, "store blobs are little-endian");
static_assert(sizeof(State) == 4 * sizeof(double) && std::is_trivially_copyable_v<State>);
static_assert(sizeof(Point2) == 2 * sizeof(double) && std::is_trivially_copyable_v<Point2>);

namespace {

constexpr int kPageSizeBytes = 65536;

constexpr const char* kSchema = R"sql(
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE scenes (scene INTEGER PRIMARY KEY, id TEXT NOT NULL UNIQUE, dt_s REAL NOT NULL,
                     seed INTEGER NOT NULL, reward_name TEXT NOT NULL);
CREATE TABLE reward_params (scene INTEGER NOT NULL, idx INTEGER NOT NULL, name TEXT NOT NULL,
                            value REAL NOT NULL, PRIMARY KEY (scene, idx));
CREATE TABLE lanes (scene INTEGER NOT NULL, idx INTEGER NOT NULL, id TEXT NOT NULL,
                    width_m REAL NOT NULL, left TEXT, right TEXT, successors TEXT NOT NULL,
                    speed_limit_mps REAL, num_points INTEGER NOT NULL, centerline BLOB NOT NULL,
                    PRIMARY KEY (scene, idx));
CREATE TABLE agents (scene INTEGER NOT NULL, idx INTEGER NOT NULL, id TEXT NOT NULL,
                     type TEXT NOT NULL, length_m REAL NOT NULL, width_m REAL NOT NULL,
                     is_ego INTEGER NOT NULL, num_rows INTEGER NOT NULL, rows BLOB NOT NULL,
                     observed BLOB NOT NULL, PRIMARY KEY (scene, idx));
CREATE TABLE replans (scene INTEGER NOT NULL, idx INTEGER NOT NULL, step INTEGER NOT NULL,
                      num_candidates INTEGER NOT NULL, horizon INTEGER NOT NULL,
                      executed INTEGER NOT NULL, candidates BLOB NOT NULL,
                      num_predicted_rewards INTEGER, predicted_rewards BLOB,
                      PRIMARY KEY (scene, idx));
CREATE TABLE predictions (scene INTEGER NOT NULL, replan INTEGER NOT NULL, idx INTEGER NOT NULL,
                          agent INTEGER NOT NULL, num_modes INTEGER NOT NULL,
                          horizon INTEGER NOT NULL, probs BLOB NOT NULL, modes BLOB NOT NULL,
                          PRIMARY KEY (scene, replan, idx));
CREATE TABLE scene_info (scene INTEGER NOT NULL, idx INTEGER NOT NULL, name TEXT NOT NULL,
                         number REAL, text TEXT, PRIMARY KEY (scene, idx));
)sql";

// Added after the first stores were written: created on a writable open when
// missing; a read-only open of a store without it reads no extras.
constexpr const char* kSceneInfoTable =
    "CREATE TABLE IF NOT EXISTS scene_info (scene INTEGER NOT NULL, idx INTEGER NOT NULL, "
    "name TEXT NOT NULL, number REAL, text TEXT, PRIMARY KEY (scene, idx))";

// Added later still: a digest of every field of each scene, written with
// the scene, so that Check() finds rows deleted or changed behind the
// store's back (a deleted prediction row reads back as a valid scene).
constexpr const char* kSceneDigestTable =
    "CREATE TABLE IF NOT EXISTS scene_digest (scene INTEGER PRIMARY KEY, digest INTEGER NOT "
    "NULL)";

constexpr const char* kChildTables[] = {"reward_params", "lanes",      "agents",      "replans",
                                        "predictions",   "scene_info", "scene_digest"};

// The statements a connection prepares (lazily) and reuses.
enum StatementId : int {
  kFindScene,
  kSceneAt,
  kCountScenes,
  kListIds,
  kSelectParams,
  kSelectLanes,
  kSelectAgents,
  kSelectReplans,
  kSelectPredictions,
  kSelectInfo,
  kInsertScene,
  kUpdateScene,
  kInsertParam,
  kInsertLane,
  kInsertAgent,
  kInsertReplan,
  kInsertPrediction,
  kInsertInfo,
  kInsertDigest,
  kSelectDigest,
  kSceneCosts,
  kNumStatements
};

constexpr std::array<const char*, kNumStatements> kSql = {
    "SELECT scene, dt_s, seed, reward_name FROM scenes WHERE id = ?1",
    "SELECT id FROM scenes ORDER BY scene LIMIT 1 OFFSET ?1",
    "SELECT count(*) FROM scenes",
    "SELECT id FROM scenes ORDER BY scene",
    "SELECT name, value FROM reward_params WHERE scene = ?1 ORDER BY idx",
    "SELECT id, width_m, left, right, successors, speed_limit_mps, num_points, centerline "
    "FROM lanes WHERE scene = ?1 ORDER BY idx",
    "SELECT id, type, length_m, width_m, is_ego, num_rows, rows, observed "
    "FROM agents WHERE scene = ?1 ORDER BY idx",
    "SELECT step, num_candidates, horizon, executed, candidates, num_predicted_rewards, "
    "predicted_rewards FROM replans WHERE scene = ?1 ORDER BY idx",
    "SELECT replan, agent, num_modes, horizon, probs, modes "
    "FROM predictions WHERE scene = ?1 ORDER BY replan, idx",
    "SELECT name, number, text FROM scene_info WHERE scene = ?1 ORDER BY idx",
    "INSERT INTO scenes (id, dt_s, seed, reward_name) VALUES (?1, ?2, ?3, ?4)",
    "UPDATE scenes SET dt_s = ?2, seed = ?3, reward_name = ?4 WHERE scene = ?1",
    "INSERT INTO reward_params VALUES (?1, ?2, ?3, ?4)",
    "INSERT INTO lanes VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
    "INSERT INTO agents VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
    "INSERT INTO replans VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
    "INSERT INTO predictions VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)",
    "INSERT INTO scene_info VALUES (?1, ?2, ?3, ?4, ?5)",
    "INSERT OR REPLACE INTO scene_digest (scene, digest) VALUES (?1, ?2)",
    "SELECT digest FROM scene_digest WHERE scene = ?1",
    "SELECT (SELECT COALESCE(sum(num_candidates * horizon), 0) FROM replans r "
    "WHERE r.scene = s.scene) * max((SELECT count(*) FROM agents a WHERE a.scene = s.scene) - 1, "
    "0) "
    "FROM scenes s ORDER BY s.scene",
};

// The store's file format (storage/sqlite_database.h).
const SqliteFileFormat kFileFormat{.kind = "hindsight store",
                                   .format = kStoreFormat,
                                   .deployment_format = kDeploymentFormat,
                                   .schema = kSchema,
                                   .upgrades = {kSceneInfoTable, kSceneDigestTable},
                                   .page_size_bytes = kPageSizeBytes,
                                   .synchronous_normal = true};

}  // namespace

struct DeploymentStore::Impl {
  explicit Impl(SqliteDatabase database) : db(std::move(database)) {}

  SqliteDatabase db;
  bool has_scene_info = false;    ///< false for a read-only store written before the table existed
  bool has_scene_digest = false;  ///< likewise

  const std::string& path() const { return db.path(); }
  std::optional<std::int64_t> FindScene(const std::string& id, Deployment* header) const;
  Deployment ReadScene(const std::string& id) const;
  void WriteScene(const Deployment& d, std::int64_t scene) const;
};

std::optional<std::int64_t> DeploymentStore::Impl::FindScene(const std::string& id,
                                                             Deployment* header) const {
  SqliteQuery q(db, kSql[kFindScene]);
  q.Bind(1, id);
  if (!q.Step()) return std::nullopt;
  if (header != nullptr) {
    header->scene = id;
    header->dt_s = q.Real(1);
    header->seed = q.Int(2);
    header->reward.name = q.Text(3, fmt::format("scene \"{}\"", id));
  }
  return q.Int(0);
}

Deployment DeploymentStore::Impl::ReadScene(const std::string& id) const {
  SqliteTransaction read(db, "BEGIN");  // one consistent snapshot of the scene
  Deployment d;
  const auto scene = FindScene(id, &d);
  if (!scene) ThrowInvalid("{}: no scene \"{}\" in the store", path(), id);
  const std::string what = fmt::format("scene \"{}\"", id);
  {
    SqliteQuery q(db, kSql[kSelectParams]);
    q.Bind(1, *scene);
    while (q.Step()) d.reward.params.emplace_back(q.Text(0, what + " reward params"), q.Real(1));
  }
  {
    SqliteQuery q(db, kSql[kSelectLanes]);
    q.Bind(1, *scene);
    while (q.Step()) {
      Lane& lane = d.map.lanes.emplace_back();
      lane.id = q.Text(0, what + " lanes");
      const std::string lane_what = fmt::format("{} lane \"{}\"", what, lane.id);
      lane.width_m = q.Real(1);
      if (!q.IsNull(2)) lane.left = q.Text(2, lane_what);
      if (!q.IsNull(3)) lane.right = q.Text(3, lane_what);
      // A JSON array of strings; anything else (even [1]) is corruption.
      const auto successors =
          nlohmann::json::parse(q.Text(4, lane_what), nullptr, /*allow_exceptions=*/false);
      if (!successors.is_array())
        ThrowInvalid("{}: corrupt store ({}: successors is not a JSON array)", path(), lane_what);
      for (const auto& s : successors) {
        if (!s.is_string())
          ThrowInvalid("{}: corrupt store ({}: successors holds {}, not a lane id)", path(),
                       lane_what, s.dump());
        lane.successors.push_back(s.get<std::string>());
      }
      if (!q.IsNull(5)) lane.speed_limit_mps = q.Real(5);
      q.Array(7, q.Int(6), &lane.centerline, what + " lane centerline");
    }
  }
  {
    SqliteQuery q(db, kSql[kSelectAgents]);
    q.Bind(1, *scene);
    while (q.Step()) {
      Agent& a = d.agents.emplace_back();
      a.id = q.Text(0, what + " agents");
      a.type = q.Text(1, fmt::format("{} agent \"{}\"", what, a.id));
      a.size = {q.Real(2), q.Real(3)};
      a.is_ego = q.Int(4) != 0;
      q.Array(6, q.Int(5), &a.rows, what + " agent rows");
      q.Array(7, q.Int(5), &a.observed, what + " agent mask");
    }
  }
  {
    SqliteQuery q(db, kSql[kSelectReplans]);
    q.Bind(1, *scene);
    while (q.Step()) {
      Replan& r = d.replans.emplace_back();
      r.step = q.Int(0);
      r.num_candidates = q.Int32(1, what + " replans");
      r.horizon = q.Int32(2, what + " replans");
      r.executed = q.Int32(3, what + " replans");
      q.Array(4, std::int64_t{r.num_candidates} * r.horizon, &r.candidates, what + " candidates");
      if (!q.IsNull(5)) q.Array(6, q.Int(5), &r.predicted_rewards.emplace(), what + " rewards");
    }
  }
  {
    SqliteQuery q(db, kSql[kSelectPredictions]);
    q.Bind(1, *scene);
    while (q.Step()) {
      const std::int64_t replan = q.Int(0);
      if (replan < 0 || replan >= static_cast<std::int64_t>(d.replans.size()))
        ThrowInvalid("{}: corrupt store ({}: prediction for replan {})", path(), what, replan);
      HumanPrediction& p = d.replans[replan].predictions.emplace_back();
      p.agent = q.Int32(1, what + " predictions");
      p.num_modes = q.Int32(2, what + " predictions");
      p.horizon = q.Int32(3, what + " predictions");
      q.Array(4, p.num_modes, &p.probs, what + " probs");
      q.Array(5, std::int64_t{p.num_modes} * p.horizon, &p.modes, what + " modes");
    }
  }
  if (has_scene_info) {
    SqliteQuery q(db, kSql[kSelectInfo]);
    q.Bind(1, *scene);
    while (q.Step()) {
      std::string name = q.Text(0, what + " scene_info");
      if (!q.IsNull(1))
        d.closed_loop.emplace_back(std::move(name), q.Real(1));
      else
        d.provenance.emplace_back(std::move(name), q.Text(2, what + " scene_info"));
    }
  }
  read.Commit();
  ValidateScene(d, path());
  return d;
}

void DeploymentStore::Impl::WriteScene(const Deployment& d, std::int64_t scene) const {
  std::int64_t info = 0;
  for (const auto& [name, value] : d.closed_loop) {
    SqliteQuery q(db, kSql[kInsertInfo]);
    q.Bind(1, scene);
    q.Bind(2, info++);
    q.Bind(3, name);
    q.Bind(4, value);
    q.BindNull(5);
    q.Run();
  }
  for (const auto& [key, value] : d.provenance) {
    SqliteQuery q(db, kSql[kInsertInfo]);
    q.Bind(1, scene);
    q.Bind(2, info++);
    q.Bind(3, key);
    q.BindNull(4);
    q.Bind(5, value);
    q.Run();
  }
  for (std::size_t i = 0; i < d.reward.params.size(); ++i) {
    SqliteQuery q(db, kSql[kInsertParam]);
    q.Bind(1, scene);
    q.Bind(2, static_cast<std::int64_t>(i));
    q.Bind(3, d.reward.params[i].first);
    q.Bind(4, d.reward.params[i].second);
    q.Run();
  }
  for (std::size_t i = 0; i < d.map.lanes.size(); ++i) {
    const Lane& lane = d.map.lanes[i];
    const std::string successors = nlohmann::json(lane.successors).dump();
    SqliteQuery q(db, kSql[kInsertLane]);
    q.Bind(1, scene);
    q.Bind(2, static_cast<std::int64_t>(i));
    q.Bind(3, lane.id);
    q.Bind(4, lane.width_m);
    lane.left ? q.Bind(5, *lane.left) : q.BindNull(5);
    lane.right ? q.Bind(6, *lane.right) : q.BindNull(6);
    q.Bind(7, successors);
    lane.speed_limit_mps ? q.Bind(8, *lane.speed_limit_mps) : q.BindNull(8);
    q.Bind(9, static_cast<std::int64_t>(lane.centerline.size()));
    q.BindArray(10, lane.centerline);
    q.Run();
  }
  for (std::size_t i = 0; i < d.agents.size(); ++i) {
    const Agent& a = d.agents[i];
    SqliteQuery q(db, kSql[kInsertAgent]);
    q.Bind(1, scene);
    q.Bind(2, static_cast<std::int64_t>(i));
    q.Bind(3, a.id);
    q.Bind(4, a.type);
    q.Bind(5, a.size.length_m);
    q.Bind(6, a.size.width_m);
    q.Bind(7, std::int64_t{a.is_ego ? 1 : 0});
    q.Bind(8, static_cast<std::int64_t>(a.rows.size()));
    q.BindArray(9, a.rows);
    q.BindArray(10, a.observed);
    q.Run();
  }
  for (std::size_t i = 0; i < d.replans.size(); ++i) {
    const Replan& r = d.replans[i];
    {
      SqliteQuery q(db, kSql[kInsertReplan]);
      q.Bind(1, scene);
      q.Bind(2, static_cast<std::int64_t>(i));
      q.Bind(3, r.step);
      q.Bind(4, std::int64_t{r.num_candidates});
      q.Bind(5, std::int64_t{r.horizon});
      q.Bind(6, std::int64_t{r.executed});
      q.BindArray(7, r.candidates);
      if (r.predicted_rewards) {
        q.Bind(8, static_cast<std::int64_t>(r.predicted_rewards->size()));
        q.BindArray(9, *r.predicted_rewards);
      } else {
        q.BindNull(8);
        q.BindNull(9);
      }
      q.Run();
    }
    for (std::size_t j = 0; j < r.predictions.size(); ++j) {
      const HumanPrediction& p = r.predictions[j];
      SqliteQuery q(db, kSql[kInsertPrediction]);
      q.Bind(1, scene);
      q.Bind(2, static_cast<std::int64_t>(i));
      q.Bind(3, static_cast<std::int64_t>(j));
      q.Bind(4, std::int64_t{p.agent});
      q.Bind(5, std::int64_t{p.num_modes});
      q.Bind(6, std::int64_t{p.horizon});
      q.BindArray(7, p.probs);
      q.BindArray(8, p.modes);
      q.Run();
    }
  }
}

namespace {

// A 64-bit digest of everything a scene holds, field by field in the order
// of the structs in driving/log/deployment.h and driving/map/road_map.h (a field added there
// must be added here), arrays as their raw float64 bytes: multiply-xorshift,
// 8 bytes at a time (about 1 ms for a 4 MB scene). Not cryptographic: it
// finds accidents and edits, not a forger.
class Digest {
 public:
  void U64(std::uint64_t w) {
    h_ = (h_ ^ w) * 0x9E3779B97F4A7C15ull;
    h_ ^= h_ >> 29;
  }
  void I64(std::int64_t v) { U64(static_cast<std::uint64_t>(v)); }
  void F64(double v) { U64(std::bit_cast<std::uint64_t>(v)); }
  void Bytes(const void* data, std::size_t n) {
    U64(n);
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + i, 8);
      U64(w);
    }
    std::uint64_t tail = 0;
    if (i < n) std::memcpy(&tail, p + i, n - i);
    U64(tail);
  }
  void Text(const std::string& t) { Bytes(t.data(), t.size()); }
  template <typename T>
  void Array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Bytes(v.data(), v.size() * sizeof(T));
  }
  void OptionalText(const std::optional<std::string>& t) {
    U64(t.has_value());
    if (t) Text(*t);
  }
  std::int64_t value() const { return static_cast<std::int64_t>(h_); }

 private:
  std::uint64_t h_ = 0x243F6A8885A308D3ull;
};

std::int64_t SceneDigest(const Deployment& d) {
  static_assert(sizeof(State) == 4 * sizeof(double) && sizeof(Point2) == 2 * sizeof(double),
                "State and Point2 are hashed as their float64 bytes");
  Digest h;
  h.Text(d.scene);
  h.F64(d.dt_s);
  h.I64(d.seed);
  h.U64(d.map.lanes.size());
  for (const Lane& l : d.map.lanes) {
    h.Text(l.id);
    h.Array(l.centerline);
    h.F64(l.width_m);
    h.OptionalText(l.left);
    h.OptionalText(l.right);
    h.U64(l.successors.size());
    for (const std::string& s : l.successors) h.Text(s);
    h.U64(l.speed_limit_mps.has_value());
    if (l.speed_limit_mps) h.F64(*l.speed_limit_mps);
  }
  h.U64(d.agents.size());
  for (const Agent& a : d.agents) {
    h.Text(a.id);
    h.Text(a.type);
    h.F64(a.size.length_m);
    h.F64(a.size.width_m);
    h.U64(a.is_ego);
    h.Array(a.rows);
    h.Array(a.observed);
  }
  h.Text(d.reward.name);
  h.U64(d.reward.params.size());
  for (const auto& [name, value] : d.reward.params) h.Text(name), h.F64(value);
  h.U64(d.replans.size());
  for (const Replan& r : d.replans) {
    h.I64(r.step);
    h.I64(r.num_candidates);
    h.I64(r.horizon);
    h.Array(r.candidates);
    h.I64(r.executed);
    h.U64(r.predictions.size());
    for (const HumanPrediction& p : r.predictions) {
      h.I64(p.agent);
      h.I64(p.num_modes);
      h.I64(p.horizon);
      h.Array(p.probs);
      h.Array(p.modes);
    }
    h.U64(r.predicted_rewards.has_value());
    if (r.predicted_rewards) h.Array(*r.predicted_rewards);
  }
  h.U64(d.closed_loop.size());
  for (const auto& [name, value] : d.closed_loop) h.Text(name), h.F64(value);
  h.U64(d.provenance.size());
  for (const auto& [key, value] : d.provenance) h.Text(key), h.Text(value);
  return h.value();
}

}  // namespace

DeploymentStore DeploymentStore::Open(const std::filesystem::path& path, Mode mode) {
  auto impl = std::make_unique<Impl>(SqliteDatabase::Open(path, mode, kFileFormat));
  impl->has_scene_info = impl->db.HasTable("scene_info");
  impl->has_scene_digest = impl->db.HasTable("scene_digest");
  return DeploymentStore(std::move(impl));
}

DeploymentStore::DeploymentStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DeploymentStore::DeploymentStore(DeploymentStore&&) noexcept = default;
DeploymentStore& DeploymentStore::operator=(DeploymentStore&&) noexcept = default;
DeploymentStore::~DeploymentStore() = default;

const std::string& DeploymentStore::path() const { return impl_->path(); }

std::size_t DeploymentStore::Count() const {
  SqliteQuery q(impl_->db, kSql[kCountScenes]);
  return q.Step() ? static_cast<std::size_t>(q.Int(0)) : 0;
}

std::vector<double> DeploymentStore::Costs() const {
  SqliteQuery q(impl_->db, kSql[kSceneCosts]);
  std::vector<double> costs;
  while (q.Step()) costs.push_back(static_cast<double>(q.Int(0)));
  return costs;
}

std::vector<std::string> DeploymentStore::Ids() const {
  SqliteQuery q(impl_->db, kSql[kListIds]);
  std::vector<std::string> ids;
  while (q.Step()) ids.push_back(q.Text(0, "scenes"));
  return ids;
}

bool DeploymentStore::Has(const std::string& id) const {
  return impl_->FindScene(id, nullptr).has_value();
}

void DeploymentStore::Put(const Deployment& d, bool replace) {
  Write(d, replace, /*skip_if_stored=*/false);
}

bool DeploymentStore::PutIfAbsent(const Deployment& d) {
  return Write(d, /*replace=*/false, /*skip_if_stored=*/true);
}

bool DeploymentStore::Write(const Deployment& d, bool replace, bool skip_if_stored) {
  if (impl_->db.read_only())
    ThrowIo("{}: cannot store scene \"{}\": the store is open read-only", impl_->path(), d.scene);
  ValidateScene(d, impl_->path());
  SqliteTransaction write(impl_->db, "BEGIN IMMEDIATE");
  std::optional<std::int64_t> scene = impl_->FindScene(d.scene, nullptr);
  if (scene && skip_if_stored) return false;  // the transaction rolls back, writing nothing
  if (scene && !replace)
    ThrowInvalid("{}: scene \"{}\" is already stored (store it with --replace to overwrite)",
                 impl_->path(), d.scene);
  if (scene) {
    for (const char* table : kChildTables)
      impl_->db.Exec(fmt::format("DELETE FROM {} WHERE scene = {}", table, *scene),
                     "replacing a scene");
    SqliteQuery q(impl_->db, kSql[kUpdateScene]);
    q.Bind(1, *scene);
    q.Bind(2, d.dt_s);
    q.Bind(3, d.seed);
    q.Bind(4, d.reward.name);
    q.Run();
  } else {
    SqliteQuery q(impl_->db, kSql[kInsertScene]);
    q.Bind(1, d.scene);
    q.Bind(2, d.dt_s);
    q.Bind(3, d.seed);
    q.Bind(4, d.reward.name);
    q.Run();
    scene = impl_->db.LastInsertRowId();
  }
  impl_->WriteScene(d, *scene);
  {
    SqliteQuery q(impl_->db, kSql[kInsertDigest]);
    q.Bind(1, *scene);
    q.Bind(2, SceneDigest(d));
    q.Run();
  }
  write.Commit();
  return true;
}

StoreCheck DeploymentStore::Check(const std::function<void()>& scene_done) const {
  StoreCheck out;
  {  // SQLite's own check of the file: pages, indexes, free lists.
    SqliteQuery q(impl_->db, "PRAGMA integrity_check(20)", "checking integrity");
    while (q.Step()) {
      std::string row = q.IsNull(0) ? "" : q.Text(0);
      // A row may hold several lines ("*** in database main ***\nPage 5: ...").
      for (std::size_t at; (at = row.find('\n')) != std::string::npos;) row.replace(at, 1, "; ");
      if (row != "ok") out.problems.push_back("SQLite integrity: " + row);
    }
  }
  for (const char* table : kChildTables) {  // rows of no scene
    if ((std::string_view(table) == "scene_info" && !impl_->has_scene_info) ||
        (std::string_view(table) == "scene_digest" && !impl_->has_scene_digest))
      continue;
    SqliteQuery q(
        impl_->db,
        fmt::format("SELECT count(*) FROM {} WHERE scene NOT IN (SELECT scene FROM scenes)", table),
        "checking integrity");
    const std::int64_t orphans = q.Step() ? q.Int(0) : 0;
    if (orphans > 0)
      out.problems.push_back(fmt::format("{} rows of table {} belong to no scene", orphans, table));
  }
  for (const std::string& id : Ids()) {
    ++out.scenes;
    try {
      const Deployment d = impl_->ReadScene(id);  // validated
      if (impl_->has_scene_digest) {
        const std::int64_t row = *impl_->FindScene(id, nullptr);
        SqliteQuery q(impl_->db, kSql[kSelectDigest]);
        q.Bind(1, row);
        if (!q.Step()) {
          ++out.without_digest;
        } else {
          if (q.Int(0) == SceneDigest(d)) {
            ++out.verified;
          } else {
            out.problems.push_back(fmt::format(
                "scene \"{}\": its content is not what was stored (the digest written with it "
                "differs): a row was deleted or changed outside hindsight",
                id));
          }
        }
      } else {
        ++out.without_digest;
      }
    } catch (const InvalidInput& e) {
      std::string what = e.what();  // without the store's path: the caller names it
      if (what.starts_with(impl_->path() + ": ")) what.erase(0, impl_->path().size() + 2);
      out.problems.push_back(std::move(what));
    }
    if (scene_done) scene_done();
  }
  return out;
}

Deployment DeploymentStore::Get(const std::string& id) const { return impl_->ReadScene(id); }

Deployment DeploymentStore::GetAt(std::size_t ordinal) const {
  std::string id;
  {
    SqliteQuery q(impl_->db, kSql[kSceneAt]);
    q.Bind(1, static_cast<std::int64_t>(ordinal));
    if (!q.Step())
      ThrowInvalid("{}: no scene at ordinal {} (the store holds {})", impl_->path(), ordinal,
                   Count());
    id = q.Text(0, "scenes");
  }
  return impl_->ReadScene(id);
}

}  // namespace hindsight
