// OptionSchema (tools/adf/option_schema.h): the arguments it renders from a parsed struct parse
// back into the same struct, for every kind of option, so adf batch's child adf run sees
// exactly the options adf batch was given.
#include "option_schema.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace adf::cli {
namespace {

enum class Colour { Red, Green };

struct Inner {
  double gain = 0.5;
  bool enabled = true;
  bool operator==(const Inner&) const = default;
};

struct Outer {
  int count = 3;
  float ratio = 0.25f;
  std::string name = "default";
  bool verbose = false;
  Colour colour = Colour::Red;
  std::int64_t steps = 0;
  double minutes = 3.0;
  Inner inner;
  bool operator==(const Outer&) const = default;
};

OptionSchema<Inner> inner_schema() {
  OptionSchema<Inner> s;
  s.value("--gain", ADF_FIELD(gain), "gain");
  s.flag("!--no-inner", ADF_FIELD(enabled), "turn the inner part off");
  return s;
}

OptionSchema<Outer> outer_schema() {
  OptionSchema<Outer> s;
  s.value("--count", ADF_FIELD(count), "count");
  s.value("--ratio", ADF_FIELD(ratio), "ratio");
  s.value("--name", ADF_FIELD(name), "name");
  s.flag("--verbose", ADF_FIELD(verbose), "verbose");
  s.choice("--colour", ADF_FIELD(colour), std::map<std::string, Colour>{{"red", Colour::Red}, {"green", Colour::Green}},
           "colour");
  s.value("--steps", ADF_FIELD(steps), "steps").forward_if([](const Outer& o) { return o.steps > 0; });
  s.value("--minutes", ADF_FIELD(minutes), "minutes").forward_if([](const Outer& o) { return o.steps == 0; });
  s.include(inner_schema(), ADF_FIELD(inner));
  return s;
}

Outer parse(std::vector<std::string> args) {
  Outer o;
  CLI::App app;
  outer_schema().add_to(app, o);
  args.insert(args.begin(), "test");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return o;
}

TEST(OptionSchema, ArgumentsParseBackToTheSameOptions) {
  // 0.1f and 1/3: values whose shortest decimal form does not round-trip at 6 digits.
  const Outer given = parse({"--count", "7", "--ratio", "0.1", "--name", "two words", "--verbose", "--colour", "GREEN",
                             "--minutes", "0.3333333333333333", "--gain", "1e-7", "--no-inner"});
  EXPECT_EQ(given.count, 7);
  EXPECT_EQ(given.ratio, 0.1f);
  EXPECT_EQ(given.colour, Colour::Green);
  EXPECT_FALSE(given.inner.enabled);
  const std::vector<std::string> args = outer_schema().arguments(given);
  EXPECT_EQ(parse(args), given);
  // Flags appear only when they differ from leaving them out; --steps only when set.
  const std::vector<std::string> defaults = outer_schema().arguments(Outer{});
  EXPECT_EQ(std::count(defaults.begin(), defaults.end(), "--verbose"), 0);
  EXPECT_EQ(std::count(defaults.begin(), defaults.end(), "--no-inner"), 0);
  EXPECT_EQ(std::count(defaults.begin(), defaults.end(), "--steps"), 0);
  EXPECT_EQ(parse(defaults), Outer{});
  const Outer by_steps = parse({"--steps", "40"});
  const std::vector<std::string> step_args = outer_schema().arguments(by_steps);
  EXPECT_EQ(std::count(step_args.begin(), step_args.end(), "--minutes"), 0);
  EXPECT_EQ(parse(step_args), by_steps);
}

TEST(OptionSchema, NamesListEveryOptionOnce) {
  EXPECT_EQ(outer_schema().names(), (std::vector<std::string>{"--count", "--ratio", "--name", "--verbose", "--colour",
                                                              "--steps", "--minutes", "--gain", "--no-inner"}));
}

}  // namespace
}  // namespace adf::cli
