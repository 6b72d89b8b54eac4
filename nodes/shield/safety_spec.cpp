#include "nodes/shield/safety_spec.hpp"

#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <sstream>

namespace corvus::shield {

using config::Section;

bool Predicate::holds(double value) const {
  if (!std::isfinite(value)) return true;  // unknown reading: out of bounds (see header)
  switch (op) {
    case Comparison::less:
      return value < threshold;
    case Comparison::less_equal:
      return value <= threshold;
    case Comparison::greater:
      return value > threshold;
    case Comparison::greater_equal:
      return value >= threshold;
  }
  return true;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSumTolerance = 1e-9;

// ---- names ------------------------------------------------------------------------------------

bool is_identifier(const std::string& s) {
  if (s.empty()) return false;
  const auto alpha = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  };
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!alpha(s[0])) return false;
  for (char c : s)
    if (!alpha(c) && !digit(c)) return false;
  return true;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::optional<int> find(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return std::nullopt;
}

// A list of names (telemetry, actions): identifiers, unique, within a size limit.
std::vector<std::string> read_name_list(const Section& sec, std::string_view key, int max,
                                        const char* what) {
  std::vector<std::string> names = sec.strings(key);
  if (names.empty()) sec.fail(key, std::string("at least one ") + what + " is required");
  if (static_cast<int>(names.size()) > max)
    sec.fail(key, "at most " + std::to_string(max) + " " + what + "s are supported, got " +
                      std::to_string(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!is_identifier(names[i]))
      sec.fail(key, std::string(what) + " " + config::quote(names[i]) +
                        " is not a name (letters, digits and _, not starting with a digit)");
    for (std::size_t j = 0; j < i; ++j)
      if (names[j] == names[i])
        sec.fail(key, std::string("duplicate ") + what + " " + config::quote(names[i]));
  }
  return names;
}

// Mapping keys in document order; yaml-cpp keeps repeated keys, so they are refused here.
std::vector<std::string> unique_keys(const Section& sec, const char* what) {
  std::vector<std::string> keys = sec.keys();
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (keys[j] == keys[i])
        sec.fail(keys[i], std::string("duplicate ") + what + " " + config::quote(keys[i]));
  return keys;
}

// ---- intervals (contradiction and shadowing checks) ---------------------------------------------

// A set of reals {x : lo <(=) x <(=) hi}. Each threshold predicate is one half-line.
struct Interval {
  double lo = -kInf;
  double hi = kInf;
  bool lo_closed = false;
  bool hi_closed = false;

  bool empty() const { return lo > hi || (lo == hi && !(lo_closed && hi_closed)); }
  // this ⊆ other (both non-empty).
  bool within(const Interval& o) const {
    const bool lo_ok = o.lo < lo || (o.lo == lo && (o.lo_closed || !lo_closed));
    const bool hi_ok = hi < o.hi || (hi == o.hi && (o.hi_closed || !hi_closed));
    return lo_ok && hi_ok;
  }
  std::string text() const {
    std::ostringstream s;
    s << (lo_closed ? "[" : "(") << lo << ", " << hi << (hi_closed ? "]" : ")");
    return s.str();
  }
};

Interval interval_of(const Predicate& p) {
  Interval i;
  switch (p.op) {
    case Comparison::less:
      i.hi = p.threshold;
      break;
    case Comparison::less_equal:
      i.hi = p.threshold;
      i.hi_closed = true;
      break;
    case Comparison::greater:
      i.lo = p.threshold;
      break;
    case Comparison::greater_equal:
      i.lo = p.threshold;
      i.lo_closed = true;
      break;
  }
  return i;
}

Interval intersect(const Interval& a, const Interval& b) {
  Interval r = a;
  if (b.lo > r.lo || (b.lo == r.lo && !b.lo_closed)) {
    r.lo_closed = b.lo == r.lo ? (r.lo_closed && b.lo_closed) : b.lo_closed;
    r.lo = b.lo;
  }
  if (b.hi < r.hi || (b.hi == r.hi && !b.hi_closed)) {
    r.hi_closed = b.hi == r.hi ? (r.hi_closed && b.hi_closed) : b.hi_closed;
    r.hi = b.hi;
  }
  return r;
}

// A conjunction of predicates as a box: one interval per telemetry variable.
using Box = std::vector<Interval>;

bool box_within(const Box& a, const Box& b) {
  for (std::size_t v = 0; v < a.size(); ++v)
    if (!a[v].within(b[v])) return false;
  return true;
}

std::string op_text(Comparison op) {
  switch (op) {
    case Comparison::less:
      return "<";
    case Comparison::less_equal:
      return "<=";
    case Comparison::greater:
      return ">";
    case Comparison::greater_equal:
      return ">=";
  }
  return "?";
}

// ---- the objective ------------------------------------------------------------------------------

// "G !name" (also "G ¬name", "G(!name)"): always avoid the failure state, 000 eq. 1. Returns the
// state name, or nullopt if the text is not of that form.
std::optional<std::string> objective_target(std::string text) {
  const auto trim = [](std::string& s) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    s = b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  trim(text);
  if (text.size() < 2 || text[0] != 'G') return std::nullopt;
  text = text.substr(1);
  trim(text);
  if (!text.empty() && text.front() == '(' && text.back() == ')') {
    text = text.substr(1, text.size() - 2);
    trim(text);
  }
  const std::string neg_utf8 = "\xC2\xAC";  // ¬
  if (text.rfind("!", 0) == 0) {
    text = text.substr(1);
  } else if (text.rfind(neg_utf8, 0) == 0) {
    text = text.substr(neg_utf8.size());
  } else {
    return std::nullopt;
  }
  trim(text);
  if (!is_identifier(text)) return std::nullopt;
  return text;
}

}  // namespace

SafetySpec load_safety_spec(std::string_view yaml_text, const std::string& source_name) {
  return load_safety_spec(config::Document::parse(yaml_text, source_name));
}

SafetySpec load_safety_spec(const config::Document& doc) {
  SafetySpec spec;
  spec.source = doc.source();
  const Section root(doc, doc.root(), "");

  spec.name = root.string("safety_spec");
  if (!is_identifier(spec.name))
    root.fail("safety_spec", config::quote(spec.name) + " is not a name");
  root.integer("version", 1, 1);
  if (root.has("description")) root.string("description");

  // ---- telemetry and actions ----
  spec.telemetry = read_name_list(root, "telemetry", kMaxTelemetry, "telemetry variable");
  spec.actions = read_name_list(root, "actions", kMaxActions, "action");
  if (find(spec.actions, "any"))
    root.fail("actions", "'any' is reserved (it stands for every unlisted action in transitions)");
  const int n_actions = static_cast<int>(spec.actions.size());

  // ---- predicates ----
  const Section preds = root.section("predicates");
  std::vector<std::string> pred_names = unique_keys(preds, "predicate");
  if (static_cast<int>(pred_names.size()) > kMaxPredicates)
    root.fail("predicates", "at most " + std::to_string(kMaxPredicates) + " predicates");
  for (const auto& pn : pred_names) {
    if (!is_identifier(pn)) preds.fail(pn, config::quote(pn) + " is not a name");
    const Section p = preds.section(pn);
    Predicate pred;
    pred.name = pn;
    const std::string var = p.string("variable");
    const auto vi = find(spec.telemetry, var);
    if (!vi)
      p.fail("variable", "unknown telemetry variable " + config::quote(var) +
                             " (telemetry: " + join(spec.telemetry) + ")");
    pred.variable = *vi;
    const std::string op = p.choice("op", {"<", "<=", ">", ">="});
    pred.op = op == "<"    ? Comparison::less
              : op == "<=" ? Comparison::less_equal
              : op == ">"  ? Comparison::greater
                           : Comparison::greater_equal;
    pred.threshold = p.number("threshold");
    p.finish();
    spec.predicates.push_back(pred);
  }

  // ---- states ----
  const std::vector<Section> state_secs = root.sections("states");
  if (state_secs.size() < 2)
    root.fail("states", "at least two states are required (the failure state and `safe`)");
  if (static_cast<int>(state_secs.size()) > kMaxStates)
    root.fail("states", "at most " + std::to_string(kMaxStates) + " states are supported");
  std::vector<std::string> state_names;
  for (std::size_t i = 0; i < state_secs.size(); ++i) {
    const Section& s = state_secs[i];
    AbstractState st;
    st.name = s.string("name");
    if (!is_identifier(st.name)) s.fail("name", config::quote(st.name) + " is not a name");
    if (const auto prev = find(state_names, st.name))
      s.fail("name", "duplicate state name " + config::quote(st.name) + " (also states[" +
                         std::to_string(*prev) + "])");
    const bool has_all = s.has("when");
    const bool has_any = s.has("when_any");
    if (has_all && has_any)
      s.fail("when_any", "give either `when` (all hold) or `when_any` (one holds), not both");
    if (has_all || has_any) {
      const char* key = has_all ? "when" : "when_any";
      st.condition = has_all ? Condition::all_of : Condition::any_of;
      const std::vector<std::string> names = s.strings(key);
      if (names.empty()) s.fail(key, "empty predicate list (omit it only for `safe`)");
      for (std::size_t k = 0; k < names.size(); ++k) {
        const auto pi = find(pred_names, names[k]);
        if (!pi)
          s.fail(key, "unknown predicate " + config::quote(names[k]) +
                          " (predicates: " + join(pred_names) + ")");
        for (std::size_t j = 0; j < k; ++j)
          if (names[j] == names[k])
            s.fail(key, "predicate " + config::quote(names[k]) + " is listed twice");
        st.predicates.push_back(*pi);
      }
    }
    s.finish();
    state_names.push_back(st.name);
    spec.states.push_back(st);
  }
  const int n_states = static_cast<int>(spec.states.size());

  // The default state: named `safe`, no predicates, last.
  const auto safe = find(state_names, "safe");
  if (!safe)
    root.fail("states",
              "no `safe` default state: end the list with {name: safe}, which has no predicates "
              "and holds whenever no earlier state does");
  spec.safe_state = *safe;
  for (int i = 0; i < n_states; ++i) {
    const bool is_safe = i == spec.safe_state;
    const Condition c = spec.states[i].condition;
    if (is_safe && c != Condition::otherwise)
      state_secs[i].fail(c == Condition::all_of ? "when" : "when_any",
                         "the default state `safe` takes no predicates: it holds otherwise");
    if (!is_safe && c == Condition::otherwise)
      state_secs[i].fail("name", "state " + config::quote(spec.states[i].name) +
                                     " has no predicates; only the default state `safe` may "
                                     "(add `when` or `when_any`)");
  }
  if (spec.safe_state != n_states - 1)
    state_secs[spec.safe_state].fail(
        "name",
        "the default state `safe` must be last: it matches any telemetry, so the states "
        "after it could never be classified");

  // Contradictions (per-variable interval intersection of a `when` conjunction) and shadowing
  // (every clause of a state lies inside a clause of an earlier state, so first-match
  // classification can never return it).
  const std::size_t n_vars = spec.telemetry.size();
  std::vector<std::vector<Box>> clauses(n_states);  // per state: boxes whose union is the state
  for (int i = 0; i < n_states; ++i) {
    const AbstractState& st = spec.states[i];
    if (st.condition == Condition::all_of) {
      Box box(n_vars);
      std::vector<std::string> lo_by(n_vars), hi_by(n_vars);  // which predicate set each bound
      for (const int pi : st.predicates) {
        const Predicate& p = spec.predicates[pi];
        const Interval add = interval_of(p);
        const Interval before = box[p.variable];
        box[p.variable] = intersect(before, add);
        if (box[p.variable].empty()) {
          const std::string& other = (p.op == Comparison::less || p.op == Comparison::less_equal)
                                         ? lo_by[p.variable]
                                         : hi_by[p.variable];
          std::ostringstream msg;
          msg << "contradictory state '" << st.name << "': predicates '" << other << "' and '"
              << p.name << "' cannot hold together (" << spec.telemetry[p.variable] << " in "
              << before.text() << " and " << op_text(p.op) << " " << p.threshold << ")";
          state_secs[i].fail("when", msg.str());
        }
        if (add.lo != -kInf) lo_by[p.variable] = p.name;
        if (add.hi != kInf) hi_by[p.variable] = p.name;
      }
      clauses[i].push_back(box);
    } else if (st.condition == Condition::any_of) {
      for (const int pi : st.predicates) {
        Box box(n_vars);
        box[spec.predicates[pi].variable] = interval_of(spec.predicates[pi]);
        clauses[i].push_back(box);
      }
    }
  }
  for (int j = 0; j < n_states; ++j) {
    if (spec.states[j].condition == Condition::otherwise) continue;
    int shadow = -1;
    bool all_shadowed = true;
    for (const Box& c : clauses[j]) {
      int found = -1;
      for (int i = 0; i < j && found < 0; ++i)
        for (const Box& earlier : clauses[i])
          if (box_within(c, earlier)) {
            found = i;
            break;
          }
      if (found < 0) {
        all_shadowed = false;
        break;
      }
      if (shadow < 0) shadow = found;
    }
    if (all_shadowed)
      state_secs[j].fail(spec.states[j].condition == Condition::all_of ? "when" : "when_any",
                         "state " + config::quote(spec.states[j].name) +
                             " can never be classified: whenever its predicates hold, the "
                             "earlier state " +
                             config::quote(spec.states[shadow].name) + " matches first");
  }

  // ---- game (read before the transitions: it names the failure state) ----
  const Section game = root.section("game");
  spec.objective = game.string("objective");
  const auto target = objective_target(spec.objective);
  if (!target)
    game.fail("objective", config::quote(spec.objective) +
                               " is not a safety objective of the form \"G !<failure state>\" "
                               "(always avoid the failure state)");
  const auto fi = find(state_names, *target);
  if (!fi)
    game.fail("objective",
              "unknown state " + config::quote(*target) + " (states: " + join(state_names) + ")");
  if (*fi == spec.safe_state)
    game.fail("objective", "the failure state cannot be the default state `safe`");
  spec.failure_state = *fi;
  const int horizon = static_cast<int>(game.integer("horizon_steps", 1, 1000000));
  const double tolerance = game.number("tolerance", 0.0, 0.5);
  game.finish();

  // ---- initial states ----
  const std::vector<std::string> initial = root.strings("initial");
  if (initial.empty()) root.fail("initial", "at least one initial state is required");
  for (std::size_t k = 0; k < initial.size(); ++k) {
    const auto si = find(state_names, initial[k]);
    if (!si)
      root.fail("initial", "unknown state " + config::quote(initial[k]) +
                               " (states: " + join(state_names) + ")");
    if (*si == spec.failure_state)
      root.fail("initial",
                "the failure state " + config::quote(initial[k]) + " cannot be initial");
    for (std::size_t j = 0; j < k; ++j)
      if (initial[j] == initial[k])
        root.fail("initial", config::quote(initial[k]) + " is listed twice");
    spec.initial_states.push_back(*si);
  }

  // ---- transitions ----
  spec.mdp = AbstractMdp(n_states, n_actions, spec.failure_state);
  const Section trans = root.section("transitions");
  const std::vector<std::string> trans_keys = unique_keys(trans, "transition entry");
  for (const auto& k : trans_keys) {
    const auto si = find(state_names, k);
    if (!si)
      trans.fail(k, "unknown state " + config::quote(k) + " (states: " + join(state_names) + ")");
    if (*si == spec.failure_state)
      trans.fail(k, "the failure state is absorbing (T(" + k + "|" + k +
                        ",a) = 1 for every action); give it no transitions");
  }
  for (int s = 0; s < n_states; ++s) {
    if (s == spec.failure_state) continue;
    const std::string& sname = state_names[s];
    if (!find(trans_keys, sname))
      trans.fail(sname, "missing: every state but the failure state needs transitions");
    const Section st = trans.section(sname);
    const std::vector<std::string> akeys = unique_keys(st, "action");
    std::vector<bool> covered(n_actions, false);
    std::optional<std::vector<double>> any_row;
    for (const auto& ak : akeys) {
      std::optional<int> ai;
      if (ak != "any") {
        ai = find(spec.actions, ak);
        if (!ai)
          st.fail(ak, "unknown action " + config::quote(ak) + " (actions: " + join(spec.actions) +
                          ", any)");
      }
      const Section dist = st.section(ak);
      const std::vector<std::string> nkeys = unique_keys(dist, "next state");
      std::vector<double> row(n_states, 0.0);
      double sum = 0.0;
      for (const auto& nk : nkeys) {
        const auto ni = find(state_names, nk);
        if (!ni)
          dist.fail(nk, "unknown next state " + config::quote(nk) +
                            " (states: " + join(state_names) + ")");
        const double p = dist.number(nk, 0.0, 1.0);
        row[*ni] = p;
        sum += p;
      }
      dist.finish();
      if (std::abs(sum - 1.0) > kSumTolerance) {
        std::ostringstream msg;
        msg.precision(12);
        msg << "next-state probabilities sum to " << sum << ", not 1 (+-1e-9)";
        st.fail(ak, msg.str());
      }
      if (ai) {
        covered[*ai] = true;
        for (int n = 0; n < n_states; ++n) spec.mdp.set_probability(s, *ai, n, row[n]);
      } else {
        any_row = row;
      }
    }
    st.finish();
    bool any_used = false;
    for (int a = 0; a < n_actions; ++a) {
      if (covered[a]) continue;
      if (!any_row)
        st.fail(spec.actions[a], "missing: no transition for action " +
                                     config::quote(spec.actions[a]) + " (list it or add `any`)");
      any_used = true;
      for (int n = 0; n < n_states; ++n) spec.mdp.set_probability(s, a, n, (*any_row)[n]);
    }
    if (any_row && !any_used)
      st.fail("any", "covers no action: every action is listed explicitly (remove `any`)");
  }
  trans.finish();
  root.finish();

  // ---- reachability from the initial states (any action, any positive probability) ----
  std::vector<bool> reached(n_states, false);
  std::deque<int> frontier;
  for (const int s : spec.initial_states) {
    reached[s] = true;
    frontier.push_back(s);
  }
  while (!frontier.empty()) {
    const int s = frontier.front();
    frontier.pop_front();
    for (int a = 0; a < n_actions; ++a)
      for (int n = 0; n < n_states; ++n)
        if (!reached[n] && spec.mdp.probability(s, a, n) > 0.0) {
          reached[n] = true;
          frontier.push_back(n);
        }
  }
  for (int s = 0; s < n_states; ++s) {
    if (reached[s]) continue;
    state_secs[s].fail("name", "state " + config::quote(state_names[s]) +
                                   " is not reachable from the initial states (" + join(initial) +
                                   ") under any action");
  }

  // ---- solve the game and refuse states that cannot be kept safe ----
  spec.game = SafetyGame::solve(spec.mdp, horizon, tolerance);
  for (int s = 0; s < n_states; ++s) {
    if (s == spec.failure_state || spec.game.has_safe_action(s)) continue;
    trans.fail(state_names[s], "state " + config::quote(state_names[s]) +
                                   " has no safe action: every action reaches " +
                                   config::quote(state_names[spec.failure_state]) +
                                   " with probability 1 within " + std::to_string(horizon) +
                                   " steps");
  }
  return spec;
}

}  // namespace corvus::shield
