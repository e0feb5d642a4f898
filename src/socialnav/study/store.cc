#include "socialnav/study/store.h"

#include <fmt/format.h>
#include <sqlite3.h>

#include <set>
#include <system_error>

#include "core/error.h"
#include "storage/sqlite_error.h"

namespace hindsight::socialnav::study {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE deployments (ordinal INTEGER PRIMARY KEY, id TEXT NOT NULL UNIQUE,
                          kind TEXT NOT NULL, json TEXT NOT NULL);
)sql";

}  // namespace

struct SocialNavStore::Impl {
  std::string path;
  bool read_only = false;
  sqlite3* db = nullptr;

  ~Impl() { sqlite3_close_v2(db); }

  // The error of the last SQLite call as one line: a file that is not SQLite
  // or is corrupt is InvalidInput (the content is bad), the rest IoError.
  [[noreturn]] void Fail(int rc, std::string_view what) const {
    ThrowSqliteError(db, rc, path, what, "hindsight socialnav store");
  }

  void Exec(const std::string& sql, std::string_view what) const {
    const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
    if (rc != SQLITE_OK) Fail(rc, what);
  }

  // One prepared statement with text bindings; finalized when it goes.
  class Query {
   public:
    Query(const Impl& impl, const char* sql, std::string_view what) : impl_(impl), what_(what) {
      const int rc = sqlite3_prepare_v2(impl.db, sql, -1, &stmt_, nullptr);
      if (rc != SQLITE_OK) impl.Fail(rc, what);
    }
    ~Query() { sqlite3_finalize(stmt_); }
    Query(const Query&) = delete;
    Query& operator=(const Query&) = delete;

    Query& Bind(int i, const std::string& text) {
      const int rc =
          sqlite3_bind_text(stmt_, i, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
      if (rc != SQLITE_OK) impl_.Fail(rc, what_);
      return *this;
    }
    // Steps once; true when a row is ready.
    bool Step() {
      const int rc = sqlite3_step(stmt_);
      if (rc == SQLITE_ROW) return true;
      if (rc != SQLITE_DONE) impl_.Fail(rc, what_);
      return false;
    }
    std::int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
    // A TEXT column; NULL means the file was written by something else.
    std::string Text(int col) const {
      const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
      if (p == nullptr)
        ThrowInvalid("{}: corrupt store ({} is NULL)", impl_.path, sqlite3_column_name(stmt_, col));
      return std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)));
    }

   private:
    const Impl& impl_;
    std::string_view what_;
    sqlite3_stmt* stmt_ = nullptr;
  };

  std::optional<std::string> Meta(const char* key) const {
    Query q(*this, "SELECT value FROM meta WHERE key = ?1", "reading the meta table");
    q.Bind(1, key);
    if (!q.Step()) return std::nullopt;
    return q.Text(0);
  }

  void CheckIsStore() const {
    sqlite3_stmt* probe = nullptr;
    const int rc =
        sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE key = 'format'", -1, &probe, nullptr);
    sqlite3_finalize(probe);
    if ((rc & 0xff) == SQLITE_ERROR)
      ThrowInvalid("{}: not a hindsight socialnav store (no meta table)", path);
    if (rc != SQLITE_OK) Fail(rc, "reading the meta table");
    const std::optional<std::string> format = Meta("format");
    if (!format)
      ThrowInvalid("{}: not a hindsight socialnav store (no 'format' row in meta)", path);
    if (*format != kSocialNavStoreFormat)
      ThrowInvalid("{}: not a hindsight socialnav store (format = '{}', expected '{}')", path,
                   *format, kSocialNavStoreFormat);
  }
};

SocialNavStore SocialNavStore::Open(const std::filesystem::path& path, Mode mode) {
  auto impl = std::make_unique<Impl>();
  impl->path = path.string();
  impl->read_only = mode == Mode::kReadOnly;
  std::error_code ec;
  if (mode != Mode::kCreate && !std::filesystem::exists(path, ec))
    ThrowIo("{}: no such store file", impl->path);
  if (std::filesystem::is_directory(path, ec))
    ThrowIo("{}: is a directory, not a store file", impl->path);
  int flags =
      SQLITE_OPEN_NOMUTEX | (impl->read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE);
  if (mode == Mode::kCreate) flags |= SQLITE_OPEN_CREATE;
  const int rc = sqlite3_open_v2(impl->path.c_str(), &impl->db, flags, nullptr);
  if (rc != SQLITE_OK) impl->Fail(rc, "opening");
  sqlite3_extended_result_codes(impl->db, 1);
  sqlite3_busy_timeout(impl->db, 10000);
  if (mode == Mode::kCreate) {
    bool empty = false;
    {
      Impl::Query q(*impl, "SELECT count(*) FROM sqlite_master", "opening");
      empty = q.Step() && q.Int(0) == 0;
    }
    if (empty) {
      impl->Exec("PRAGMA journal_mode = DELETE", "creating");
      impl->Exec("BEGIN IMMEDIATE", "creating");
      try {
        impl->Exec(kSchema, "creating the schema");
        impl->Exec(fmt::format("INSERT INTO meta VALUES ('format', '{}'), ('deployment_format', "
                               "'{}')",
                               kSocialNavStoreFormat, kSocialNavFormat),
                   "creating the schema");
        impl->Exec("COMMIT", "creating the schema");
      } catch (...) {
        sqlite3_exec(impl->db, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
      }
    }
  }
  impl->CheckIsStore();
  return SocialNavStore(std::move(impl));
}

SocialNavStore::SocialNavStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SocialNavStore::SocialNavStore(SocialNavStore&&) noexcept = default;
SocialNavStore& SocialNavStore::operator=(SocialNavStore&&) noexcept = default;
SocialNavStore::~SocialNavStore() = default;

const std::string& SocialNavStore::path() const { return impl_->path; }

std::size_t SocialNavStore::size() const {
  Impl::Query q(*impl_, "SELECT count(*) FROM deployments", "counting deployments");
  return q.Step() ? static_cast<std::size_t>(q.Int(0)) : 0;
}

std::vector<std::string> SocialNavStore::Ids() const {
  Impl::Query q(*impl_, "SELECT id FROM deployments ORDER BY ordinal", "listing deployments");
  std::vector<std::string> ids;
  while (q.Step()) ids.push_back(q.Text(0));
  return ids;
}

bool SocialNavStore::Has(const std::string& id) const {
  Impl::Query q(*impl_, "SELECT 1 FROM deployments WHERE id = ?1", "finding a deployment");
  return q.Bind(1, id).Step();
}

std::optional<std::string> SocialNavStore::Planner() const { return impl_->Meta("planner"); }

void SocialNavStore::Put(std::span<const SocialNavDeployment> deployments, bool replace) {
  if (impl_->read_only)
    ThrowIo("{}: cannot store deployments: the store is open read-only", impl_->path);
  // Everything is checked before the transaction starts.
  std::vector<std::string> documents;
  std::set<std::string> ids;
  std::optional<std::string> planner = Planner();
  for (const SocialNavDeployment& d : deployments) {
    if (std::string why = ValidateDeployment(d); !why.empty())
      ThrowInvalid("{}: deployment \"{}\": {}", impl_->path, d.id, why);
    if (!ids.insert(d.id).second && !replace)
      ThrowInvalid("{}: deployment \"{}\" is given twice", impl_->path, d.id);
    if (!planner) planner = d.planner_spec;
    if (d.planner_spec != *planner)
      ThrowInvalid(
          "{}: deployment \"{}\" is of planner \"{}\", the store's deployments of planner \"{}\": "
          "a store holds one planner's deployments (use another store)",
          impl_->path, d.id, d.planner_spec, *planner);
    if (!replace && Has(d.id))
      ThrowInvalid(
          "{}: deployment \"{}\" is already stored (replace it explicitly, e.g. "
          "`--replace`)",
          impl_->path, d.id);
    documents.push_back(DeploymentToJson(d));
  }
  if (deployments.empty()) return;
  impl_->Exec("BEGIN IMMEDIATE", "beginning a transaction");
  try {
    Impl::Query meta(*impl_, "INSERT OR IGNORE INTO meta VALUES ('planner', ?1)",
                     "writing the meta table");
    meta.Bind(1, *planner).Step();
    for (std::size_t i = 0; i < deployments.size(); ++i) {
      const SocialNavDeployment& d = deployments[i];
      const std::string kind(ToString(d.kind));
      if (replace && Has(d.id)) {
        Impl::Query q(*impl_, "UPDATE deployments SET kind = ?2, json = ?3 WHERE id = ?1",
                      "replacing a deployment");
        q.Bind(1, d.id).Bind(2, kind).Bind(3, documents[i]).Step();
      } else {
        Impl::Query q(*impl_, "INSERT INTO deployments (id, kind, json) VALUES (?1, ?2, ?3)",
                      "writing a deployment");
        q.Bind(1, d.id).Bind(2, kind).Bind(3, documents[i]).Step();
      }
    }
    impl_->Exec("COMMIT", "committing");
  } catch (...) {
    sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::string SocialNavStore::GetJson(const std::string& id) const {
  Impl::Query q(*impl_, "SELECT json FROM deployments WHERE id = ?1", "reading a deployment");
  if (!q.Bind(1, id).Step()) ThrowInvalid("{}: no deployment \"{}\" in the store", impl_->path, id);
  return q.Text(0);
}

SocialNavDeployment SocialNavStore::Get(const std::string& id) const {
  return ParseDeploymentJson(GetJson(id), impl_->path);
}

std::vector<SocialNavDeployment> SocialNavStore::GetAll() const {
  Impl::Query q(*impl_, "SELECT json FROM deployments ORDER BY ordinal", "reading deployments");
  std::vector<SocialNavDeployment> all;
  while (q.Step()) all.push_back(ParseDeploymentJson(q.Text(0), impl_->path));
  return all;
}

}  // namespace hindsight::socialnav::study
