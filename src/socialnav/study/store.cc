#include "socialnav/study/store.h"

#include <fmt/format.h>

#include <set>
#include <utility>

#include "core/error.h"
#include "storage/id_list.h"
#include "storage/sqlite_database.h"

namespace hindsight::socialnav::study {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE deployments (ordinal INTEGER PRIMARY KEY, id TEXT NOT NULL UNIQUE,
                          kind TEXT NOT NULL, json TEXT NOT NULL);
)sql";

// The store's file format (storage/sqlite_database.h).
const SqliteFileFormat kFileFormat{.kind = "hindsight socialnav store",
                                   .format = kSocialNavStoreFormat,
                                   .deployment_format = kSocialNavFormat,
                                   .schema = kSchema};

}  // namespace

struct SocialNavStore::Impl {
  explicit Impl(SqliteDatabase database) : db(std::move(database)) {}

  SqliteDatabase db;
  const std::string& path() const { return db.path(); }
};

SocialNavStore SocialNavStore::Open(const std::filesystem::path& path, Mode mode) {
  return SocialNavStore(std::make_unique<Impl>(SqliteDatabase::Open(path, mode, kFileFormat)));
}

SocialNavStore::SocialNavStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SocialNavStore::SocialNavStore(SocialNavStore&&) noexcept = default;
SocialNavStore& SocialNavStore::operator=(SocialNavStore&&) noexcept = default;
SocialNavStore::~SocialNavStore() = default;

const std::string& SocialNavStore::path() const { return impl_->path(); }

std::size_t SocialNavStore::Count() const {
  SqliteQuery q(impl_->db, "SELECT count(*) FROM deployments", "counting deployments");
  return q.Step() ? static_cast<std::size_t>(q.Int(0)) : 0;
}

std::vector<std::string> SocialNavStore::Ids() const {
  SqliteQuery q(impl_->db, "SELECT id FROM deployments ORDER BY ordinal", "listing deployments");
  std::vector<std::string> ids;
  while (q.Step()) ids.push_back(q.Text(0));
  return ids;
}

bool SocialNavStore::Has(const std::string& id) const {
  SqliteQuery q(impl_->db, "SELECT 1 FROM deployments WHERE id = ?1", "finding a deployment");
  return q.Bind(1, id).Step();
}

std::optional<std::string> SocialNavStore::Planner() const { return impl_->db.Meta("planner"); }

void SocialNavStore::CheckPlanner(const std::string& planner_spec) const {
  if (std::optional<std::string> stored = Planner(); stored && *stored != planner_spec)
    ThrowInvalid(
        "{}: holds deployments of planner \"{}\", not \"{}\": a store holds one planner's "
        "deployments (write to another --out)",
        impl_->path(), *stored, planner_spec);
}

void SocialNavStore::Put(std::span<const SocialNavDeployment> deployments, bool replace) {
  if (impl_->db.read_only())
    ThrowIo("{}: cannot store deployments: the store is open read-only", impl_->path());
  // Everything is checked before the transaction starts.
  std::vector<std::string> documents;
  std::set<std::string> ids;
  std::optional<std::string> planner = Planner();
  for (const SocialNavDeployment& d : deployments) {
    if (std::string why = ValidateDeployment(d); !why.empty())
      ThrowInvalid("{}: deployment \"{}\": {}", impl_->path(), d.id, why);
    if (!ids.insert(d.id).second && !replace)
      ThrowInvalid("{}: deployment \"{}\" is given twice", impl_->path(), d.id);
    if (!planner) planner = d.planner_spec;
    if (d.planner_spec != *planner)
      ThrowInvalid(
          "{}: deployment \"{}\" is of planner \"{}\", the store's deployments of planner "
          "\"{}\": a store holds one planner's deployments (use another store)",
          impl_->path(), d.id, d.planner_spec, *planner);
    if (!replace && Has(d.id))
      ThrowInvalid(
          "{}: deployment \"{}\" is already stored (replace it explicitly, e.g. "
          "`--replace`)",
          impl_->path(), d.id);
    documents.push_back(DeploymentToJson(d));
  }
  if (deployments.empty()) return;
  SqliteTransaction write(impl_->db, "BEGIN IMMEDIATE");
  SqliteQuery(impl_->db, "INSERT OR IGNORE INTO meta VALUES ('planner', ?1)",
              "writing the meta table")
      .Bind(1, *planner)
      .Run();
  for (std::size_t i = 0; i < deployments.size(); ++i) {
    const SocialNavDeployment& d = deployments[i];
    const std::string kind(ToString(d.kind));
    const bool swap = replace && Has(d.id);  // in place: it keeps its ordinal
    SqliteQuery(impl_->db,
                swap ? "UPDATE deployments SET kind = ?2, json = ?3 WHERE id = ?1"
                     : "INSERT INTO deployments (id, kind, json) VALUES (?1, ?2, ?3)",
                swap ? "replacing a deployment" : "writing a deployment")
        .Bind(1, d.id)
        .Bind(2, kind)
        .Bind(3, documents[i])
        .Run();
  }
  write.Commit();
}

std::string SocialNavStore::GetJson(const std::string& id) const {
  SqliteQuery q(impl_->db, "SELECT json FROM deployments WHERE id = ?1", "reading a deployment");
  if (!q.Bind(1, id).Step())
    ThrowInvalid("{}: no deployment \"{}\" in the store", impl_->path(), id);
  return q.Text(0);
}

SocialNavDeployment SocialNavStore::Get(const std::string& id) const {
  return ParseDeploymentJson(GetJson(id), impl_->path());
}

SocialNavDeployment SocialNavStore::GetAt(std::size_t ordinal) const {
  std::string id;
  {
    SqliteQuery q(impl_->db, "SELECT id FROM deployments ORDER BY ordinal LIMIT 1 OFFSET ?1",
                  "reading a deployment");
    if (!q.Bind(1, static_cast<std::int64_t>(ordinal)).Step())
      ThrowInvalid("{}: no deployment at ordinal {} (the store holds {})", impl_->path(), ordinal,
                   Count());
    id = q.Text(0);
  }
  return Get(id);
}

std::vector<SocialNavDeployment> SocialNavStore::GetAll() const {
  SqliteQuery q(impl_->db, "SELECT json FROM deployments ORDER BY ordinal", "reading deployments");
  std::vector<SocialNavDeployment> all;
  while (q.Step()) all.push_back(ParseDeploymentJson(q.Text(0), impl_->path()));
  return all;
}

std::vector<SocialNavDeployment> SocialNavStore::GetSome(
    const std::vector<std::string>& ids) const {
  if (ids.empty()) return GetAll();
  std::vector<SocialNavDeployment> out;
  for (std::string id : ids) {
    if (!Has(id) && Has("case-" + id)) id = "case-" + id;  // a case by its name
    if (!Has(id)) {
      const std::vector<std::string> known = Ids();
      ThrowInvalid("{}: no deployment \"{}\" (known: {} ({} deployments))", impl_->path(), id,
                   QuoteSomeIds(known), known.size());
    }
    out.push_back(Get(id));
  }
  return out;
}

StoredSetups FindStoredSetups(const SocialNavStore& store,
                              const std::vector<DeploymentSetup>& setups, int num_samples,
                              bool replace) {
  StoredSetups out;
  out.kept.resize(setups.size());
  std::vector<std::string> clashes;
  for (std::size_t i = 0; i < setups.size(); ++i) {
    if (replace || !store.Has(setups[i].id)) {
      out.todo.push_back(i);
      continue;
    }
    out.kept[i] = store.Get(setups[i].id);
    if (!IsDeploymentOfSetup(out.kept[i], setups[i], num_samples)) clashes.push_back(setups[i].id);
  }
  if (!clashes.empty())
    ThrowInvalid(
        "{}: already holds deployment \"{}\"{} simulated with other options (seed, samples or "
        "setup): pass --replace to overwrite, or write to another --out",
        store.path(), clashes[0],
        clashes.size() > 1 ? fmt::format(" (and {} more of this run)", clashes.size() - 1) : "");
  return out;
}

}  // namespace hindsight::socialnav::study
