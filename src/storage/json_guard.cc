#include "storage/json_guard.h"

#include <set>
#include <utility>

namespace hindsight {
namespace {

using Json = nlohmann::ordered_json;

// nlohmann's SAX events to a tree, as its own DOM parser builds it, plus the
// depth bound and the unique-key rule.
class BoundedBuilder {
 public:
  BoundedBuilder(const std::string& source, const std::function<std::string()>& hint)
      : source_(source), hint_(hint) {}

  Json& root() { return root_; }

  bool null() { return Add(nullptr); }
  bool boolean(bool v) { return Add(v); }
  bool number_integer(Json::number_integer_t v) { return Add(v); }
  bool number_unsigned(Json::number_unsigned_t v) { return Add(v); }
  bool number_float(Json::number_float_t v, const Json::string_t&) { return Add(v); }
  bool string(Json::string_t& v) { return Add(std::move(v)); }
  bool binary(Json::binary_t& v) { return Add(Json::binary(std::move(v))); }

  bool start_object(std::size_t) {
    Open(Json::object());
    keys_.emplace_back();
    return true;
  }
  bool key(Json::string_t& k) {
    if (!keys_.back().insert(k).second)
      ThrowInvalid("{}: {}duplicate key {:?} in one JSON object: keys must be unique", source_,
                   hint_ ? hint_() : std::string(), k);
    // Appended, not looked up: ordered_map's operator[] searches the object
    // linearly, and the key is known to be new.
    auto& members = stack_.back()->get_ref<Json::object_t&>();
    members.Container::emplace_back(std::move(k), nullptr);
    member_ = &members.Container::back().second;
    return true;
  }
  bool end_object() {
    stack_.pop_back();
    keys_.pop_back();
    return true;
  }
  bool start_array(std::size_t) {
    Open(Json::array());
    return true;
  }
  bool end_array() {
    stack_.pop_back();
    return true;
  }
  template <typename Exception>
  bool parse_error(std::size_t, const std::string&, const Exception& e) {
    throw e;
  }

 private:
  // Places a value where the parser is: the root, the next element of an
  // array, or the member whose key came last. Returns where it went.
  template <typename V>
  Json* Place(V&& v) {
    if (stack_.empty()) {
      root_ = Json(std::forward<V>(v));
      return &root_;
    }
    Json& parent = *stack_.back();
    if (parent.is_array()) {
      parent.emplace_back(std::forward<V>(v));
      return &parent.back();
    }
    *member_ = Json(std::forward<V>(v));
    return member_;
  }
  template <typename V>
  bool Add(V&& v) {
    Place(std::forward<V>(v));
    return true;
  }
  void Open(Json container) {
    if (stack_.size() >= static_cast<std::size_t>(kMaxJsonDepth))
      ThrowInvalid("{}: JSON nested deeper than {} levels: no hindsight format nests that deep",
                   source_, kMaxJsonDepth);
    stack_.push_back(Place(std::move(container)));
  }

  const std::string& source_;
  const std::function<std::string()>& hint_;
  Json root_;
  std::vector<Json*> stack_;                 ///< open containers, outermost first
  std::vector<std::set<std::string>> keys_;  ///< keys seen in each open object
  Json* member_ = nullptr;                   ///< the value of the last key
};

}  // namespace

Json ParseBoundedJson(std::string_view text, const std::string& source,
                      const std::function<std::string()>& hint) {
  BoundedBuilder builder(source, hint);
  Json::sax_parse(text.begin(), text.end(), &builder);
  return std::move(builder.root());
}

}  // namespace hindsight
