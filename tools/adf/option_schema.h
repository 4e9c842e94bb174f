#pragma once
// One definition of a group of command-line options: how each is declared to CLI11 and how its
// current value is written back as arguments. A command that forwards options to a child
// process (adf batch -> adf run) renders them from the same definition that parses them, so the
// two cannot drift apart.
//
//   OptionSchema<bake::BakeOptions> s;
//   s.value("--pairs", ADF_FIELD(pairs), "Number of sampled pose pairs");
//   s.add_to(cmd, options);          // declares --pairs, bound to options.pairs
//   s.arguments(options);            // {"--pairs", "20"}
//
// A field is a generic lambda returning a reference to a member (ADF_FIELD), so that it serves a
// const object (arguments) as well as a mutable one (add_to).
#include <CLI/CLI.hpp>
#include <charconv>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace adf::cli {

// [](auto& o) -> auto& { return o.member; }: member may be a path (a.b.c) or an element (v[i]).
#define ADF_FIELD(member) [](auto& o_) -> auto& { return o_.member; }

// The argument text of a value, read back exactly by CLI11.
inline std::string argument_text(const std::string& v) { return v; }
inline std::string argument_text(const std::filesystem::path& v) { return v.string(); }
inline std::string argument_text(bool v) { return v ? "true" : "false"; }
template <class T>
std::string argument_text(T v) requires std::is_arithmetic_v<T> {
  if constexpr (std::is_floating_point_v<T>) {
    char buf[64];  // the shortest text that reads back as exactly v (0.01f -> "0.01")
    const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  } else {
    return std::to_string(v);
  }
}

template <class Options>
class OptionSchema {
 public:
  using Declared = std::map<std::string, CLI::Option*>;  // option name -> its CLI11 option
  using Condition = std::function<bool(const Options&)>;

  // --name VALUE. configure: extra CLI11 settings (->check(...), ->capture_default_str()).
  template <class Field>
  OptionSchema& value(std::string name, Field field, std::string help,
                      std::function<void(CLI::Option*)> configure = {}) {
    entries_.push_back(
        {name,
         [name, field, help, configure](CLI::App& cmd, Options& o) {
           CLI::Option* opt = cmd.add_option(name, field(o), help);
           if (configure) configure(opt);
           return opt;
         },
         [name, field](const Options& o, std::vector<std::string>& args) {
           args.push_back(name);
           args.push_back(argument_text(field(o)));
         },
         {}});
    return *this;
  }

  // --name VALUE with VALUE one of `names` (case-insensitive); the field holds the mapped value.
  template <class Field, class E>
  OptionSchema& choice(std::string name, Field field, std::map<std::string, E> names, std::string help) {
    entries_.push_back(
        {name,
         [name, field, names, help](CLI::App& cmd, Options& o) {
           return cmd.add_option(name, field(o), help)->transform(CLI::CheckedTransformer(names, CLI::ignore_case));
         },
         [name, field, names](const Options& o, std::vector<std::string>& args) {
           for (const auto& [text, e] : names)
             if (e == field(o)) {
               args.push_back(name);
               args.push_back(text);
               return;
             }
         },
         {}});
    return *this;
  }

  // A switch. "--name" sets the bool field to true; "!--no-name" (CLI11's negation) to false.
  // It is forwarded when the field differs from what leaving the switch out gives.
  template <class Field>
  OptionSchema& flag(std::string name, Field field, std::string help) {
    const bool negated = !name.empty() && name[0] == '!';
    const std::string bare = negated ? name.substr(1) : name;
    entries_.push_back({bare,
                        [name, field, help](CLI::App& cmd, Options& o) { return cmd.add_flag(name, field(o), help); },
                        [bare, field, negated](const Options& o, std::vector<std::string>& args) {
                          if (static_cast<bool>(field(o)) != negated) args.push_back(bare);
                        },
                        {}});
    return *this;
  }

  // The last option added is forwarded only where `when` holds (e.g. --minutes without --steps).
  OptionSchema& forward_if(Condition when) {
    entries_.back().forward_when = std::move(when);
    return *this;
  }

  // Every option of `group`, bound to the sub-object `field` of Options.
  template <class Group, class Field>
  OptionSchema& include(const OptionSchema<Group>& group, Field field) {
    for (const typename OptionSchema<Group>::Entry& e : group.entries_)
      entries_.push_back({e.name, [add = e.add, field](CLI::App& cmd, Options& o) { return add(cmd, field(o)); },
                          [forward = e.forward, when = e.forward_when, field](const Options& o,
                                                                               std::vector<std::string>& args) {
                            if (!when || when(field(o))) forward(field(o), args);
                          },
                          {}});
    return *this;
  }

  // Declares every option on `cmd`, bound to the members of `o` (which must outlive parsing).
  Declared add_to(CLI::App& cmd, Options& o) const {
    Declared declared;
    for (const Entry& e : entries_) declared[e.name] = e.add(cmd, o);
    return declared;
  }

  // The arguments that reproduce `o` through add_to's options, in definition order.
  std::vector<std::string> arguments(const Options& o) const {
    std::vector<std::string> args;
    for (const Entry& e : entries_)
      if (!e.forward_when || e.forward_when(o)) e.forward(o, args);
    return args;
  }

  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const Entry& e : entries_) n.push_back(e.name);
    return n;
  }

 private:
  template <class>
  friend class OptionSchema;
  struct Entry {
    std::string name;
    std::function<CLI::Option*(CLI::App&, Options&)> add;
    std::function<void(const Options&, std::vector<std::string>&)> forward;
    Condition forward_when;
  };
  std::vector<Entry> entries_;
};

}  // namespace adf::cli
