// The HTML report: PNG data URIs, base64, histograms, self-containedness, and every image
// loading in real headless Chromium.
#include "adf/audit/html_report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <regex>

#include "adf/audit/dataset_audit.h"
#include "adf/audit/png_data_uri.h"
#include "adf/audit/svg_histogram.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/validate/validation_io.h"
#include "audit/audit_test_dataset.h"
#include "support/test_support.h"

namespace adf::audit {
namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

TEST(PngDataUri, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
}

TEST(PngDataUri, EncodesAPngThatDecodesBackToTheSamePixels) {
  Image8 img(5, 3);
  for (std::size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = static_cast<std::uint8_t>(17 * i);
  const std::string png = encode_png(img);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const fs::path path = test::temp_dir("png") / "back.png";
  write_text_atomically(path, png);
  const Image8 back = read_image_rgb8(path);
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.rgb, img.rgb);
  EXPECT_EQ(png_data_uri(img).rfind("data:image/png;base64,", 0), 0u);
}

TEST(PngDataUri, ThumbnailsAreAtMostTheTargetWidth) {
  EXPECT_EQ(thumbnail(Image8(640, 480), 320).width, 320);
  EXPECT_EQ(thumbnail(Image8(400, 300), 320).width, 200);
  EXPECT_EQ(thumbnail(Image8(64, 48), 320).width, 64);
}

TEST(SvgHistogram, CountsBinsAndOutOfRangeValues) {
  Histogram h = make_histogram(0.0, 1.0, 4);
  for (double v : {0.0, 0.1, 0.3, 0.99, 1.0, -0.5, 2.0}) h.add(v);
  h.add(std::nan(""));
  EXPECT_EQ(h.counts, (std::vector<std::size_t>{2, 1, 0, 2}));
  EXPECT_EQ(h.below, 1u);
  EXPECT_EQ(h.above, 1u);
  EXPECT_EQ(h.non_finite, 1u);
  const std::string svg = histogram_svg(h, "a<b", 0.5);
  EXPECT_EQ(count(svg, "<rect"), 5u);  // background + 4 bars
  EXPECT_NE(svg.find("a&lt;b"), std::string::npos);
  EXPECT_NE(svg.find("<line"), std::string::npos);
}

struct ReportFixture {
  fs::path dataset, report;
};

constexpr std::size_t kImagesPerPair = 9;  // 2 frames, flow, validity, 5 mask channels
constexpr std::size_t kValidationPairs = 2;
constexpr std::size_t kImagesPerValidationPair = 5;  // photo, render, warped photo, error, validity

// A validation of two held-out pairs as adf run lays it out (ROOT/validation beside
// ROOT/dataset): its figures made up, its images small gradients.
void write_test_validation(const fs::path& dir) {
  validate::ValidationReport r;
  r.model = "model", r.scene = "scene", r.renderer = "field", r.mlp_precision = "fp32";
  for (std::size_t k = 0; k < kValidationPairs; ++k) {
    validate::PairValidation p;
    p.index = static_cast<int>(k), p.view_i = 3 + 16 * p.index, p.view_j = p.view_i + 1;
    p.name_i = "images/" + std::to_string(p.view_i) + ".png", p.name_j = "images/" + std::to_string(p.view_j) + ".png";
    p.width = 24, p.height = 16;
    p.metrics.warp_error = 4.0 + p.index, p.metrics.warp_error_classical = 4.1, p.metrics.warp_error_ratio = 0.98;
    Image8 img(24, 16);
    for (std::size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = static_cast<std::uint8_t>(i % 255);
    p.images = {img, img, img, img, img};
    r.pairs.push_back(p);
  }
  r.overall.warp_error = 4.5;
  validate::write_validation(dir, r);
}

ReportFixture make_report(const std::string& name, bool with_audit, bool with_validation = false) {
  const fs::path root = test::temp_dir(name);
  ReportFixture f{root / "dataset", root / "report.html"};
  test::write_test_dataset(f.dataset, {test::exact_labels(), test::exact_labels()});
  if (with_audit) {
    test::write_test_scene(root / "scene");
    write_text_atomically(f.dataset / "audit.json", audit_json(audit_dataset(f.dataset, root / "scene")));
  }
  if (with_validation) write_test_validation(root / "validation");
  write_report(f.dataset, f.report);
  return f;
}

TEST(HtmlReport, IsSelfContainedWithEveryImageAndHistogram) {
  const ReportFixture f = make_report("report", true);
  const std::string html = read_text_file(f.report);
  EXPECT_EQ(count(html, "<img "), 2 * kImagesPerPair);
  EXPECT_EQ(count(html, "<img src=\"data:image/png;base64,"), 2 * kImagesPerPair);
  EXPECT_EQ(count(html, "<svg "), 5u);  // flow magnitude + 4 masks
  EXPECT_NE(html.find("Label audit"), std::string::npos);
  EXPECT_NE(html.find("all but M_dc"), std::string::npos);
  // No external resources: no scripts, links, remote URLs or @import.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
}

// adf run's layout: the validation beside the dataset is found and shown, one row and five
// images per held-out pair; an explicit --validation that does not exist is an error.
TEST(HtmlReport, ShowsTheValidationPanelBesideTheDataset) {
  const ReportFixture f = make_report("report_validation", false, true);
  const std::string html = read_text_file(f.report);
  EXPECT_NE(html.find("Validation on held-out photos"), std::string::npos);
  EXPECT_EQ(count(html, "<img "), 2 * kImagesPerPair + kValidationPairs * kImagesPerValidationPair);
  EXPECT_NE(html.find("images/3.png, images/4.png"), std::string::npos);
  EXPECT_NE(html.find("photo j warped to i by the labels"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  ReportOptions o;
  o.validation = f.dataset.parent_path() / "nowhere";
  EXPECT_THROW(report_html(f.dataset, o), InputError);
  o.validation = f.dataset.parent_path() / "validation";  // the folder, given explicitly
  EXPECT_EQ(report_html(f.dataset, o), html);
}

TEST(HtmlReport, WithoutAuditJsonHasNoAuditSection) {
  const ReportFixture f = make_report("no_audit", false);
  const std::string html = read_text_file(f.report);
  EXPECT_EQ(html.find("Label audit"), std::string::npos);
  EXPECT_EQ(count(html, "<img "), 2 * kImagesPerPair);
}

// Runs a command, returning its stdout.
std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  pclose(pipe);
  return out;
}

TEST(HtmlReport, EveryImageLoadsInHeadlessChromium) {
  const fs::path chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << chromium << " is absent (tools/install-deps --test installs it): skipped";
  const ReportFixture f = make_report("chromium", true, true);
  // A copy of the report with a test-only script that, on load, checks every image and writes
  // the result into the DOM that --dump-dom prints.
  std::string html = read_text_file(f.report);
  const std::string probe =
      "<script>window.addEventListener('load', function () {"
      "var imgs = document.images, broken = 0;"
      "for (var i = 0; i < imgs.length; ++i) if (!imgs[i].complete || imgs[i].naturalWidth === 0) ++broken;"
      "var d = document.createElement('div'); d.id = 'adf-probe';"
      "d.textContent = 'ADF_IMAGES=' + imgs.length + ' ADF_BROKEN=' + broken + ' ADF_SVG=' +"
      " document.getElementsByTagName('svg').length + ' ADF_END';"
      "document.body.appendChild(d); });</script>";
  const std::size_t end = html.rfind("</body>");
  ASSERT_NE(end, std::string::npos);
  html.insert(end, probe);
  const fs::path probed = f.report.parent_path() / "probed.html";
  write_text_atomically(probed, html);
  const fs::path profile = f.report.parent_path() / "chromium-profile";
  fs::create_directories(profile);
  const std::string command = "timeout 60 " + chromium.string() +
                              " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                              " --disable-background-networking --disable-component-update --disable-sync"
                              " --virtual-time-budget=5000 --user-data-dir=" + profile.string() +
                              " --dump-dom file://" + fs::absolute(probed).string() + " 2>/dev/null";
  const std::string dom = run(command);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex("ADF_IMAGES=(\\d+) ADF_BROKEN=(\\d+) ADF_SVG=(\\d+) ADF_END")))
      << "chromium printed no probe result; first 500 chars of its output:\n" << dom.substr(0, 500);
  EXPECT_EQ(std::stoul(m[1].str()), 2 * kImagesPerPair + kValidationPairs * kImagesPerValidationPair);
  EXPECT_EQ(std::stoul(m[2].str()), 0u) << "images that failed to load";
  EXPECT_EQ(std::stoul(m[3].str()), 5u);
}

TEST(HtmlReport, ProbeDetectsABrokenImage) {
  // The chromium check must be able to fail: a corrupt data URI is reported as broken.
  const fs::path chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << chromium << " is absent (tools/install-deps --test installs it): skipped";
  const fs::path dir = test::temp_dir("broken");
  const std::string html =
      "<!DOCTYPE html><html><body><img src=\"data:image/png;base64,AAAA\">"
      "<img src=\"" + png_data_uri(Image8(4, 4)) + "\">"
      "<script>window.addEventListener('load', function () {"
      "var imgs = document.images, broken = 0;"
      "for (var i = 0; i < imgs.length; ++i) if (!imgs[i].complete || imgs[i].naturalWidth === 0) ++broken;"
      "var d = document.createElement('div'); d.textContent = 'ADF_BROKEN=' + broken + ' ADF_END';"
      "document.body.appendChild(d); });</script></body></html>";
  write_text_atomically(dir / "broken.html", html);
  fs::create_directories(dir / "profile");
  const std::string dom = run("timeout 60 " + chromium.string() +
                              " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                              " --disable-background-networking --disable-component-update --disable-sync"
                              " --virtual-time-budget=5000 --user-data-dir=" + (dir / "profile").string() +
                              " --dump-dom file://" + fs::absolute(dir / "broken.html").string() + " 2>/dev/null");
  EXPECT_NE(dom.find("ADF_BROKEN=1 ADF_END"), std::string::npos) << dom.substr(0, 500);
}

}  // namespace
}  // namespace adf::audit
