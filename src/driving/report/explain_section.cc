#include "driving/report/explain_section.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "report/svg.h"

namespace hindsight {
namespace {

std::string Number(const nlohmann::json& v, int digits) {
  if (!v.is_number()) return "–";
  return fmt::format("{:.{}f}", v.get<double>(), digits);
}

std::string Text(const nlohmann::json& v) {
  return v.is_string() ? EscapeXml(v.get<std::string>()) : std::string("–");
}

}  // namespace

std::string RenderExplainSection(const std::string& json, const std::string& path,
                                 const std::map<std::string, std::string>& scene_pages) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(json);
  } catch (const nlohmann::json::exception& e) {
    ThrowInvalid("{}: not a hindsight.explain/1 file ({})", path, e.what());
  }
  if (!doc.is_object() || doc.value("format", "") != "hindsight.explain/1" ||
      !doc.contains("scenes") || !doc["scenes"].is_array())
    ThrowInvalid("{}: not a hindsight.explain/1 file (hindsight explain --json writes one)", path);
  std::string out =
      "<section id=\"explain\">\n<h2>Responsible agents</h2>\n"
      "<p>Whose error was it, at the highest-GRM replan of each scene <code>hindsight "
      "explain</code> "
      "explained (" +
      EscapeXml(path) +
      "). <em>Log</em>: RM = r_best − r_exec splits into one interaction term per agent and "
      "ego-only terms; the top contributor is the agent with the largest term, its share its "
      "fraction of RM. <em>GRM</em>: the agent whose removal from every candidate's reward moves "
      "GRM most. <em>Causal</em>: the planner re-run with that agent's prediction replaced by "
      "its observed future; the responsible agent is the one whose correction lowers RM most.</p>\n"
      "<table id=\"explain-table\">\n<tr><th>scene</th><th>step</th><th>GRM</th><th>RM</th>"
      "<th>top contributor (log)</th><th>share</th><th>GRM-dominant</th><th>responsible "
      "(causal)</th><th>RM drop</th><th>agree</th></tr>\n";
  for (const nlohmann::json& s : doc["scenes"]) {
    const std::string scene = s.value("scene", "");
    std::string cell = EscapeXml(scene);
    if (const auto it = scene_pages.find(scene); it != scene_pages.end())
      cell = fmt::format("<a href=\"{}\">{}</a>", EscapeXml(it->second), cell);
    const nlohmann::json& top = s.contains("top_agent") ? s["top_agent"] : nlohmann::json();
    std::string causal = "not re-planned", drop = "–", agree = "–";
    if (s.contains("causal") && s["causal"].is_object()) {
      const nlohmann::json& c = s["causal"];
      const nlohmann::json& ct = c.contains("top_agent") ? c["top_agent"] : nlohmann::json();
      causal = ct.is_string() ? Text(ct) : "none";
      if (!c.value("reproduced", false)) causal += " (not reproduced)";
      if (ct.is_string() && c.contains("agents"))
        for (const nlohmann::json& a : c["agents"])
          if (a.value("agent", "") == ct.get<std::string>()) drop = Number(a["rm_drop"], 3);
      if (ct.is_string() && top.is_string()) agree = ct == top ? "yes" : "no";
    }
    const std::string share = s.contains("top_share") && s["top_share"].is_number()
                                  ? fmt::format("{:.0f}%", 100 * s["top_share"].get<double>())
                                  : std::string("–");
    out += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td></tr>\n",
        cell, s.contains("step") ? fmt::format("{}", s["step"].get<long long>()) : "–",
        Number(s.value("grm", nlohmann::json()), 3), Number(s.value("rm", nlohmann::json()), 3),
        Text(top), share, Text(s.value("grm_agent", nlohmann::json())), causal, drop, agree);
  }
  out += "</table>\n";
  if (doc.contains("agreement") && doc["agreement"].is_object()) {
    const nlohmann::json& g = doc["agreement"];
    out += fmt::format(
        "<p>Of {} replans with RM &gt; 0 that the causal re-plan reproduced exactly, {} have a "
        "single correction that lowers RM; in {} of those it is the log's top contributor.</p>\n",
        g.value("replans", 0), g.value("causal_top", 0), g.value("agree", 0));
  }
  out += "</section>\n";
  return out;
}

}  // namespace hindsight
