// The calibration map (see calibration_map.hpp). Reads the `live` object into plain structs
// (naming the member that is wrong), fits the field frame into the map area at one scale for both
// axes (a map, not a chart), then writes the SVG element by element. Everything the reader's eye
// needs to judge is drawn true to scale except the error ellipse, whose exaggeration factor is
// printed next to it.
#include "calibration_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <vector>

namespace fieldtrack::cli {

namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kWidth = 1140, kHeight = 780;
constexpr double kMapLeft = 20, kMapTop = 96, kMapWidth = 700, kMapHeight = 664;
constexpr double kPanelLeft = 740;
constexpr double kMinEllipsePx = 15;  // below this the 1σ ellipse is exaggerated
constexpr double kHeadingArrowPx = 70;
constexpr double kLineHeight = 13;
constexpr std::size_t kMaxLabelLinesPerPoint = 4;
constexpr const char* kGreen = "#1a9641";
constexpr const char* kAmber = "#e08a00";
constexpr const char* kRed = "#d7191c";

// ---- reading `live` ----------------------------------------------------------------------------

struct Point {
  std::string id;
  double x = 0, y = 0, z = 0;
};
struct Sight {
  std::string point;
  double azimuth_arcsec = 0, elevation_arcsec = 0, normalized = 0;
  bool outlier = false;
};
struct MapInput {
  std::string id, created, note, model, method;
  double x = 0, y = 0, z = 0, heading_deg = 0;
  double sigma_x = 0, sigma_y = 0, sigma_z = 0, sigma_heading_deg = 0;
  double rms_arcsec = 0, sigma_arcsec = 20;
  std::vector<Point> points;
  std::vector<Sight> sights;  // sighting i with residual i
  std::vector<std::string> warnings;
  std::optional<std::array<double, 3>> covariance;  // xx, xy, yy
};

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw std::invalid_argument("calibration map: " + path + ": " + what);
}

const json& member(const json& object, const std::string& path, const char* key) {
  if (!object.is_object()) bad(path, "expected an object");
  const auto it = object.find(key);
  if (it == object.end()) bad(path + "." + key, "missing");
  return *it;
}

double number(const json& object, const std::string& path, const char* key) {
  const json& v = member(object, path, key);
  if (!v.is_number() || !std::isfinite(v.get<double>())) bad(path + "." + key, "expected a finite number");
  return v.get<double>();
}

std::string text(const json& object, const std::string& path, const char* key, bool required = true) {
  if (!required && (!object.is_object() || !object.contains(key) || object[key].is_null())) return {};
  const json& v = member(object, path, key);
  if (!v.is_string()) bad(path + "." + key, "expected a string");
  return v.get<std::string>();
}

const json& array(const json& object, const std::string& path, const char* key) {
  const json& v = member(object, path, key);
  if (!v.is_array()) bad(path + "." + key, "expected an array");
  return v;
}

std::optional<std::array<double, 3>> read_covariance(const json& live) {
  if (!live.contains("covariance_xy_m2") || live["covariance_xy_m2"].is_null()) return std::nullopt;
  const json& c = live["covariance_xy_m2"];
  const std::string path = "live.covariance_xy_m2";
  if (!c.is_array() || c.size() != 2 || !c[0].is_array() || !c[1].is_array() || c[0].size() != 2 ||
      c[1].size() != 2)
    bad(path, "expected [[xx, xy], [yx, yy]]");
  std::array<std::array<double, 2>, 2> m{};
  for (std::size_t r = 0; r < 2; ++r) {
    for (std::size_t k = 0; k < 2; ++k) {
      const json& v = c[r][k];
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        bad(path + "[" + std::to_string(r) + "][" + std::to_string(k) + "]", "expected a finite number");
      m[r][k] = v.get<double>();
    }
  }
  const double scale = std::max({std::abs(m[0][0]), std::abs(m[1][1]), 1e-300});
  if (m[0][0] < 0 || m[1][1] < 0 || std::abs(m[0][1] - m[1][0]) > 1e-6 * scale)
    bad(path, "not a covariance (negative variance or not symmetric)");
  return std::array<double, 3>{m[0][0], 0.5 * (m[0][1] + m[1][0]), m[1][1]};
}

void read_problem(const json& problem, MapInput& in) {
  const std::string path = "live.problem";
  const json& points = array(problem, path, "control_points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string p = path + ".control_points[" + std::to_string(i) + "]";
    in.points.push_back({text(points[i], p, "id"), number(points[i], p, "x"), number(points[i], p, "y"),
                         number(points[i], p, "z")});
  }
  if (in.points.empty()) bad(path + ".control_points", "no control points");
  const json& sightings = array(problem, path, "sightings");
  for (std::size_t i = 0; i < sightings.size(); ++i) {
    const std::string p = path + ".sightings[" + std::to_string(i) + "]";
    const std::string id = text(sightings[i], p, "point");
    if (std::none_of(in.points.begin(), in.points.end(), [&](const Point& c) { return c.id == id; }))
      bad(p + ".point", "\"" + id + "\" is not a control point");
    in.sights.push_back({id});
  }
  if (problem.contains("sigma_arcsec")) in.sigma_arcsec = number(problem, path, "sigma_arcsec");
  in.model = text(problem, path, "model", false);
  if (in.model.empty()) in.model = "level";
}

void read_solution(const json& solution, MapInput& in) {
  const std::string path = "live.solution";
  const json& station = member(solution, path, "station");
  in.x = number(station, path + ".station", "x");
  in.y = number(station, path + ".station", "y");
  in.z = number(station, path + ".station", "z");
  in.heading_deg = number(solution, path, "heading_deg");
  const json& sigma = member(solution, path, "sigma");
  in.sigma_x = number(sigma, path + ".sigma", "x");
  in.sigma_y = number(sigma, path + ".sigma", "y");
  in.sigma_z = number(sigma, path + ".sigma", "z");
  in.sigma_heading_deg = number(sigma, path + ".sigma", "heading_deg");
  in.method = text(solution, path, "method", false);
  if (solution.contains("rms_arcsec")) in.rms_arcsec = number(solution, path, "rms_arcsec");
  const json& residuals = array(solution, path, "residuals");
  if (residuals.size() != in.sights.size())
    bad(path + ".residuals", std::to_string(residuals.size()) + " residuals for " +
                                 std::to_string(in.sights.size()) + " sightings (expected one per sighting)");
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    const std::string p = path + ".residuals[" + std::to_string(i) + "]";
    const json& r = residuals[i];
    if (text(r, p, "point") != in.sights[i].point)
      bad(p + ".point", "\"" + text(r, p, "point") + "\" but sighting " + std::to_string(i) + " is of \"" +
                            in.sights[i].point + "\"");
    in.sights[i].azimuth_arcsec = number(r, p, "azimuth_arcsec");
    in.sights[i].elevation_arcsec = number(r, p, "elevation_arcsec");
    in.sights[i].normalized = number(r, p, "normalized");
    const json& outlier = member(r, p, "outlier");
    if (!outlier.is_boolean()) bad(p + ".outlier", "expected true or false");
    in.sights[i].outlier = outlier.get<bool>();
  }
  if (solution.contains("warnings")) {
    const json& warnings = array(solution, path, "warnings");
    for (std::size_t i = 0; i < warnings.size(); ++i) {
      if (!warnings[i].is_string()) bad(path + ".warnings[" + std::to_string(i) + "]", "expected a string");
      in.warnings.push_back(warnings[i].get<std::string>());
    }
  }
}

MapInput read_input(const json& live) {
  if (!live.is_object())
    bad("live", live.is_null() ? "null: there is no live calibration" : "expected an object");
  MapInput in;
  in.id = text(live, "live", "id");
  in.created = text(live, "live", "created", false);
  in.note = text(live, "live", "note", false);
  read_problem(member(live, "live", "problem"), in);
  read_solution(member(live, "live", "solution"), in);
  in.covariance = read_covariance(live);
  return in;
}

// ---- SVG text ----------------------------------------------------------------------------------

// Valid UTF-8 with every XML special escaped; bytes that cannot appear in XML 1.0 become '?'.
std::string xml(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool valid = n > 0 && i + n <= s.size();
    for (std::size_t k = 1; valid && k < n; ++k)
      valid = (static_cast<unsigned char>(s[i + k]) & 0xC0) == 0x80;
    if (!valid) {
      out += '?';
      ++i;
      continue;
    }
    if (n == 1) {
      switch (c) {
        case '&':
          out += "&amp;";
          break;
        case '<':
          out += "&lt;";
          break;
        case '>':
          out += "&gt;";
          break;
        case '"':
          out += "&quot;";
          break;
        case '\'':
          out += "&apos;";
          break;
        default:
          out += (c < 0x20 && c != '\t') || c == 0x7F ? '?' : static_cast<char>(c);
      }
    } else {
      out.append(s.substr(i, n));
    }
    i += n;
  }
  return out;
}

std::string fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  std::string s = buffer;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // no "-0.0"
  return s;
}

std::string signed_fixed(double v, int decimals) {
  const std::string s = fixed(v, decimals);
  return s[0] == '-' || s.find_first_not_of("0.") == std::string::npos ? s : "+" + s;
}

// 1, 2 or 5 times a power of ten, the smallest at or above \p v.
double nice_at_least(double v) {
  const double decade = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= v * (1 - 1e-12)) return m * decade;
  }
  return 10 * decade;
}

// 1, 2 or 5 times a power of ten, the largest at or below \p v.
double nice_at_most(double v) {
  const double decade = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * decade <= v * (1 + 1e-12)) return m * decade;
  }
  return decade;
}

const char* residual_colour(const Sight& s) {
  if (s.outlier || std::abs(s.normalized) >= 3) return kRed;
  return std::abs(s.normalized) >= 2 ? kAmber : kGreen;
}

class Svg {
 public:
  void raw(const std::string& s) { out_ += s + "\n"; }
  void line(double x1, double y1, double x2, double y2, const std::string& attributes) {
    raw("<line x1=\"" + fixed(x1, 2) + "\" y1=\"" + fixed(y1, 2) + "\" x2=\"" + fixed(x2, 2) + "\" y2=\"" +
        fixed(y2, 2) + "\" " + attributes + "/>");
  }
  void text(double x, double y, const std::string& content, const std::string& attributes = "") {
    raw("<text x=\"" + fixed(x, 2) + "\" y=\"" + fixed(y, 2) + "\"" +
        (attributes.empty() ? "" : " " + attributes) + ">" + xml(content) + "</text>");
  }
  std::string str() const { return out_; }

 private:
  std::string out_;
};

// ---- the map -----------------------------------------------------------------------------------

// Field metres to map pixels: one scale for both axes, +y up the page.
struct Frame {
  double px_per_m = 1, x0 = 0, y0 = 0;
  double sx(double x) const { return kMapLeft + (x - x0) * px_per_m; }
  double sy(double y) const { return kMapTop + kMapHeight - (y - y0) * px_per_m; }
};

Frame fit_frame(const MapInput& in) {
  double lo_x = std::min(in.x, 0.0), hi_x = std::max(in.x, 0.0), lo_y = in.y,
         hi_y = in.y;  // x = 0 always shows
  for (const auto& p : in.points) {
    lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x);
    lo_y = std::min(lo_y, p.y), hi_y = std::max(hi_y, p.y);
  }
  const double pad = std::max(0.15 * std::max(hi_x - lo_x, hi_y - lo_y), 1.0);
  lo_x -= pad, hi_x += pad, lo_y -= pad, hi_y += pad;
  Frame f;
  f.px_per_m = std::min(kMapWidth / (hi_x - lo_x), kMapHeight / (hi_y - lo_y));
  f.x0 = 0.5 * (lo_x + hi_x) - 0.5 * kMapWidth / f.px_per_m;  // centred in the map area
  f.y0 = 0.5 * (lo_y + hi_y) - 0.5 * kMapHeight / f.px_per_m;
  return f;
}

struct EllipsePx {
  double rx = 0, ry = 0;  // 1σ semi-axes, drawn (exaggerated) pixels
  double major_m = 0, minor_m = 0;
  double rotate_deg = 0;  // SVG rotation of the major axis (clockwise on screen)
  double factor = 1;
};

// The 1σ ellipse of a 2x2 covariance: eigenvalues λ1 ≥ λ2 of [[a, b], [b, c]], the major axis at
// θ = ½·atan2(2b, a − c) counter-clockwise from +x in the field; on screen (+y down) that is −θ.
EllipsePx ellipse_of(const std::array<double, 3>& cov, const Frame& f) {
  const double a = cov[0], b = cov[1], c = cov[2];
  const double mean = 0.5 * (a + c), root = std::hypot(0.5 * (a - c), b);
  EllipsePx e;
  e.major_m = std::sqrt(std::max(mean + root, 0.0));
  e.minor_m = std::sqrt(std::max(mean - root, 0.0));
  const double theta_deg = 0.5 * std::atan2(2 * b, a - c) * 180 / kPi;
  e.rotate_deg = -theta_deg;
  const double true_px = e.major_m * f.px_per_m;
  if (true_px > 0 && true_px < kMinEllipsePx) e.factor = nice_at_least(kMinEllipsePx / true_px);
  e.rx = e.major_m * f.px_per_m * e.factor;
  e.ry = e.minor_m * f.px_per_m * e.factor;
  return e;
}

std::string length_text(double m) {
  if (m >= 1) return fixed(m, m >= 10 ? 0 : 1) + " m";
  if (m >= 0.01) return fixed(m * 100, 1) + " cm";
  return fixed(m * 1000, m >= 0.001 ? 1 : 3) + " mm";
}

std::string times(double factor) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.0f", factor);
  return std::string("\xC3\x97") + buffer;  // ×
}

void draw_header(Svg& svg, const MapInput& in) {
  svg.text(20, 30, "Calibration " + in.id, "id=\"title\" font-size=\"18\" font-weight=\"bold\"");
  svg.text(20, 52,
           "heading " + fixed(in.heading_deg, 3) + "\xC2\xB0 \xC2\xB1 " + fixed(in.sigma_heading_deg, 3) +
               "\xC2\xB0 (1\xCF\x83)   station x " + fixed(in.x, 2) + " \xC2\xB1 " + fixed(in.sigma_x, 3) +
               " m, y " + fixed(in.y, 2) + " \xC2\xB1 " + fixed(in.sigma_y, 3) + " m, z " + fixed(in.z, 2) +
               " \xC2\xB1 " + fixed(in.sigma_z, 3) + " m",
           "id=\"heading-text\" font-size=\"13\"");
  std::string details = "created " + (in.created.empty() ? std::string("?") : in.created) + " \xC2\xB7 " +
                        std::to_string(in.sights.size()) + " sightings of " +
                        std::to_string(in.points.size()) + " control points \xC2\xB7 model " + in.model;
  if (!in.method.empty()) details += ", " + in.method;
  details += " \xC2\xB7 rms " + fixed(in.rms_arcsec, 1) + "\xE2\x80\xB3 (\xCF\x83 " +
             fixed(in.sigma_arcsec, 1) + "\xE2\x80\xB3 per reading)";
  if (!in.note.empty()) details += " \xC2\xB7 note: " + in.note;
  svg.text(20, 72, details, "font-size=\"12\" fill=\"#444\"");
}

// \return whether the marks are off the centerline, so that the line through them was drawn too.
bool draw_centerline(Svg& svg, const MapInput& in, const Frame& f) {
  const double x = f.sx(0);
  svg.line(x, kMapTop, x, kMapTop + kMapHeight,
           "id=\"centerline\" stroke=\"#555\" stroke-width=\"1.5\" "
           "stroke-dasharray=\"14 6 3 6\"");
  svg.text(x + 4, kMapTop + 14, "runway centerline (x = 0)", "font-size=\"11\" fill=\"#555\"");
  // When the marks are not on the centerline, the line through them too (total least squares).
  double mx = 0, my = 0;
  for (const auto& p : in.points) mx += p.x / static_cast<double>(in.points.size());
  for (const auto& p : in.points) my += p.y / static_cast<double>(in.points.size());
  double sxx = 0, sxy = 0, syy = 0, off = 0;
  for (const auto& p : in.points) {
    sxx += (p.x - mx) * (p.x - mx), sxy += (p.x - mx) * (p.y - my), syy += (p.y - my) * (p.y - my);
    off = std::max(off, std::abs(p.x));
  }
  if (in.points.size() < 2 || off * f.px_per_m < 2) return false;
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double reach = 2 * (kMapWidth + kMapHeight) / f.px_per_m;
  svg.line(f.sx(mx - reach * std::cos(angle)), f.sy(my - reach * std::sin(angle)),
           f.sx(mx + reach * std::cos(angle)), f.sy(my + reach * std::sin(angle)),
           "id=\"point-line\" stroke=\"#999\" stroke-dasharray=\"4 4\" clip-path=\"url(#map-area)\"");
  return true;
}

void draw_sight_lines(Svg& svg, const MapInput& in, const Frame& f,
                      const std::map<std::string, Point>& by_id) {
  for (std::size_t i = 0; i < in.sights.size(); ++i) {
    const Sight& s = in.sights[i];
    const Point& p = by_id.at(s.point);
    svg.raw("<line id=\"sight-" + std::to_string(i) + "\" class=\"sight\" x1=\"" + fixed(f.sx(in.x), 2) +
            "\" y1=\"" + fixed(f.sy(in.y), 2) + "\" x2=\"" + fixed(f.sx(p.x), 2) + "\" y2=\"" +
            fixed(f.sy(p.y), 2) + "\" stroke=\"" + residual_colour(s) + "\" stroke-width=\"1.6\"" +
            (s.outlier ? " stroke-dasharray=\"6 4\"" : "") + "><title>" +
            xml("#" + std::to_string(i + 1) + " " + s.point + ": azimuth " +
                signed_fixed(s.azimuth_arcsec, 1) + "\xE2\x80\xB3, elevation " +
                signed_fixed(s.elevation_arcsec, 1) + "\xE2\x80\xB3, normalized " + fixed(s.normalized, 2) +
                (s.outlier ? ", outlier" : "")) +
            "</title></line>");
  }
}

struct LabelBlock {
  std::size_t point = 0;
  double anchor_x = 0, anchor_y = 0, top = 0;
  bool right = true;
  std::vector<std::pair<std::string, const char*>> lines;  // text, colour
};

// Labels beside each control point, on the side away from the station, pushed apart vertically
// so that neighbours never overlap (a leader line shows where a block moved from).
std::vector<LabelBlock> place_labels(const MapInput& in, const Frame& f) {
  std::vector<LabelBlock> blocks;
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const Point& p = in.points[i];
    LabelBlock b{i, f.sx(p.x), f.sy(p.y), 0, f.sx(p.x) >= f.sx(in.x), {{p.id, "#222"}}};
    std::size_t shown = 0, hidden = 0;
    for (std::size_t k = 0; k < in.sights.size(); ++k) {
      const Sight& s = in.sights[k];
      if (s.point != p.id) continue;
      if (shown == kMaxLabelLinesPerPoint) {
        ++hidden;
        continue;
      }
      ++shown;
      b.lines.emplace_back("#" + std::to_string(k + 1) + " az " + signed_fixed(s.azimuth_arcsec, 1) +
                               "\xE2\x80\xB3 el " + signed_fixed(s.elevation_arcsec, 1) + "\xE2\x80\xB3  " +
                               fixed(std::abs(s.normalized), 1) + "\xCF\x83" + (s.outlier ? " outlier" : ""),
                           residual_colour(s));
    }
    if (hidden > 0) b.lines.emplace_back("+" + std::to_string(hidden) + " more sightings", "#444");
    b.top = b.anchor_y - 4;
    blocks.push_back(std::move(b));
  }
  for (bool right : {true, false}) {
    std::vector<LabelBlock*> side;
    for (auto& b : blocks)
      if (b.right == right) side.push_back(&b);
    std::sort(side.begin(), side.end(),
              [](const LabelBlock* a, const LabelBlock* b) { return a->top < b->top; });
    double floor = kMapTop + 4;
    for (auto* b : side) {
      b->top = std::max(b->top, floor);
      floor = b->top + kLineHeight * static_cast<double>(b->lines.size()) + 4;
    }
    const double overflow = floor - (kMapTop + kMapHeight);
    for (auto* b : side) b->top -= std::max(overflow, 0.0);
  }
  return blocks;
}

void draw_points(Svg& svg, const MapInput& in, const Frame& f) {
  for (const auto& b : place_labels(in, f)) {
    const Point& p = in.points[b.point];
    const bool sighted =
        std::any_of(in.sights.begin(), in.sights.end(), [&](const Sight& s) { return s.point == p.id; });
    svg.raw("<circle id=\"point-" + std::to_string(b.point) + "\" class=\"control-point\" cx=\"" +
            fixed(b.anchor_x, 2) + "\" cy=\"" + fixed(b.anchor_y, 2) +
            "\" r=\"4\" stroke=\"#222\" stroke-width=\"1.5\" fill=\"" + (sighted ? "#222" : "white") +
            "\"><title>" + xml(p.id) + "</title></circle>");
    const double x = b.anchor_x + (b.right ? 10 : -10);
    const std::string anchor = b.right ? "start" : "end";
    if (std::abs(b.top + 4 - b.anchor_y) > 2)
      svg.line(b.anchor_x, b.anchor_y, x, b.top + 8, "stroke=\"#aaa\" stroke-width=\"0.8\"");
    for (std::size_t k = 0; k < b.lines.size(); ++k) {
      const std::string attributes =
          (k == 0 ? "class=\"point-label\" font-weight=\"bold\" " : "class=\"residual-label\" ") +
          std::string("font-size=\"11\" text-anchor=\"") + anchor + "\" fill=\"" + b.lines[k].second + "\"";
      svg.text(x, b.top + 8 + kLineHeight * static_cast<double>(k), b.lines[k].first, attributes);
    }
  }
}

std::optional<EllipsePx> draw_station(Svg& svg, const MapInput& in, const Frame& f) {
  const double cx = f.sx(in.x), cy = f.sy(in.y);
  std::optional<EllipsePx> e;
  if (in.covariance) {
    e = ellipse_of(*in.covariance, f);
    svg.raw("<ellipse id=\"station-ellipse\" cx=\"" + fixed(cx, 2) + "\" cy=\"" + fixed(cy, 2) + "\" rx=\"" +
            fixed(e->rx, 3) + "\" ry=\"" + fixed(e->ry, 3) + "\" transform=\"rotate(" +
            fixed(e->rotate_deg, 3) + " " + fixed(cx, 2) + " " + fixed(cy, 2) +
            ")\" fill=\"#2b83ba\" fill-opacity=\"0.25\" stroke=\"#2b83ba\" " + "stroke-width=\"1.5\"/>");
  }
  // The line of sight at azimuth 0: R's +y, which is Rz(ψ)·(0, 1) = (−sin ψ, cos ψ) in the field.
  const double psi = in.heading_deg * kPi / 180;
  const double dx = -std::sin(psi), dy = -std::cos(psi);  // on screen, +y down
  const double tx = cx + kHeadingArrowPx * dx, ty = cy + kHeadingArrowPx * dy;
  svg.line(cx, cy, tx, ty, "id=\"heading-arrow\" stroke=\"#2b83ba\" stroke-width=\"2.5\"");
  const double hx = tx - 10 * dx, hy = ty - 10 * dy;
  svg.raw("<polygon points=\"" + fixed(tx, 2) + "," + fixed(ty, 2) + " " + fixed(hx - 5 * dy, 2) + "," +
          fixed(hy + 5 * dx, 2) + " " + fixed(hx + 5 * dy, 2) + "," + fixed(hy - 5 * dx, 2) +
          "\" fill=\"#2b83ba\"/>");
  svg.text(
      tx + 6 * dx + (dx >= 0 ? 2 : -2), ty + 6 * dy + 4, "az 0\xC2\xB0",
      std::string("font-size=\"11\" fill=\"#2b83ba\" text-anchor=\"") + (dx >= 0 ? "start" : "end") + "\"");
  svg.raw("<circle id=\"station\" cx=\"" + fixed(cx, 2) + "\" cy=\"" + fixed(cy, 2) +
          "\" r=\"3\" fill=\"#2b83ba\" stroke=\"white\" stroke-width=\"1\"><title>station</title></circle>");
  const bool left = cx < f.sx(0);
  svg.text(cx + (left ? -8 : 8), cy + 18, "station",
           std::string("font-size=\"12\" font-weight=\"bold\" fill=\"#2b83ba\" text-anchor=\"") +
               (left ? "end" : "start") + "\"");
  return e;
}

void draw_scale(Svg& svg, const Frame& f) {
  const double length_m = nice_at_most(150 / f.px_per_m);
  const double x = kMapLeft + 16, y = kMapTop + kMapHeight - 18, w = length_m * f.px_per_m;
  svg.line(x, y, x + w, y, "id=\"scale-bar\" stroke=\"#222\" stroke-width=\"3\"");
  svg.line(x, y - 5, x, y + 5, "stroke=\"#222\"");
  svg.line(x + w, y - 5, x + w, y + 5, "stroke=\"#222\"");
  svg.text(x + w / 2, y - 8, length_text(length_m),
           "id=\"scale-label\" font-size=\"12\" text-anchor=\"middle\"");
}

// The field axes, seen from above, the glyph's top-left corner at (\p x, \p y).
void draw_axes(Svg& svg, double x, double y) {
  const double ax = x + 10, ay = y + 50;
  svg.line(ax, ay, ax + 40, ay, "stroke=\"#222\" stroke-width=\"1.5\"");
  svg.raw("<polygon points=\"" + fixed(ax + 46, 2) + "," + fixed(ay, 2) + " " + fixed(ax + 38, 2) + "," +
          fixed(ay - 4, 2) + " " + fixed(ax + 38, 2) + "," + fixed(ay + 4, 2) + "\" fill=\"#222\"/>");
  svg.line(ax, ay, ax, ay - 40, "stroke=\"#222\" stroke-width=\"1.5\"");
  svg.raw("<polygon points=\"" + fixed(ax, 2) + "," + fixed(ay - 46, 2) + " " + fixed(ax - 4, 2) + "," +
          fixed(ay - 38, 2) + " " + fixed(ax + 4, 2) + "," + fixed(ay - 38, 2) + "\" fill=\"#222\"/>");
  svg.text(ax + 50, ay + 4, "+x", "font-size=\"12\"");
  svg.text(ax + 8, ay - 40, "+y along the runway", "font-size=\"12\"");
  svg.text(ax + 70, ay + 4, "(field frame G from above)", "font-size=\"11\" fill=\"#444\"");
}

// Word-wrapped lines of at most \p width characters.
std::vector<std::string> wrap(const std::string& s, std::size_t width) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t end = s.find(' ', start);
    if (end == std::string::npos) end = s.size();
    const std::string word = s.substr(start, end - start);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    start = end + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

void draw_panel(Svg& svg, const MapInput& in, const std::optional<EllipsePx>& e, bool point_line) {
  double y = kMapTop + 14;
  const double x = kPanelLeft;
  svg.text(x, y, "Legend", "font-size=\"13\" font-weight=\"bold\"");
  y += 22;
  svg.raw("<ellipse cx=\"" + fixed(x + 12, 2) + "\" cy=\"" + fixed(y - 4, 2) +
          "\" rx=\"11\" ry=\"5\" fill=\"#2b83ba\" fill-opacity=\"0.25\" stroke=\"#2b83ba\"/>");
  if (e) {
    svg.text(x + 30, y,
             "station, 1\xCF\x83 error ellipse" +
                 (e->factor > 1 ? " exaggerated " + times(e->factor) : std::string(", true size")),
             "id=\"ellipse-legend\" font-size=\"12\"");
    y += 15;
    svg.text(x + 30, y,
             std::string(e->factor > 1 ? "true " : "") + "1\xCF\x83 semi-axes " + length_text(e->major_m) +
                 " \xC3\x97 " + length_text(e->minor_m) + ", major axis " + fixed(-e->rotate_deg, 1) +
                 "\xC2\xB0 from +x",
             "font-size=\"11\" fill=\"#444\"");
  } else {
    svg.text(x + 30, y, "station (no covariance given: no ellipse)",
             "id=\"ellipse-legend\" font-size=\"12\"");
  }
  y += 22;
  svg.line(x, y - 4, x + 24, y - 4, "stroke=\"#2b83ba\" stroke-width=\"2.5\"");
  svg.text(x + 30, y, "heading: line of sight at azimuth 0\xC2\xB0", "font-size=\"12\"");
  y += 22;
  svg.raw("<circle cx=\"" + fixed(x + 12, 2) + "\" cy=\"" + fixed(y - 4, 2) + "\" r=\"4\" fill=\"#222\"/>");
  svg.text(x + 30, y, "control point (hollow: not sighted)", "font-size=\"12\"");
  if (point_line) {
    y += 22;
    svg.line(x, y - 4, x + 24, y - 4, "stroke=\"#999\" stroke-dasharray=\"4 4\"");
    svg.text(x + 30, y, "line through the control points (off x = 0)", "font-size=\"12\"");
  }
  y += 22;
  svg.text(x, y, "sight lines by normalized residual |w|:", "font-size=\"12\"");
  for (const auto& [colour, label] :
       {std::pair{kGreen, "|w| < 2"}, std::pair{kAmber, "2 \xE2\x89\xA4 |w| < 3"},
        std::pair{kRed, "|w| \xE2\x89\xA5 3 or outlier (dashed)"}}) {
    y += 17;
    svg.line(x + 8, y - 4, x + 32, y - 4, std::string("stroke=\"") + colour + "\" stroke-width=\"2\"");
    svg.text(x + 40, y, label, "font-size=\"12\"");
  }
  y += 17;
  svg.text(x, y, "labels: #sighting, residual (observed \xE2\x88\x92 predicted), |w|",
           "font-size=\"11\" fill=\"#444\"");

  y += 16;
  draw_axes(svg, x, y);
  y += 90;
  svg.text(x, y, in.warnings.empty() ? "No warnings" : "Warnings", "font-size=\"13\" font-weight=\"bold\"");
  for (const auto& warning : in.warnings) {
    bool first = true;
    for (const auto& line : wrap(warning, 50)) {
      y += 15;
      if (y > kHeight - 10) return;
      svg.text(x + (first ? 0 : 10), y, (first ? "\xE2\x80\xA2 " : "") + line,
               "class=\"warning\" font-size=\"12\" fill=\"#a33\"");
      first = false;
    }
  }
}

}  // namespace

std::string render_calibration_map(const json& live) {
  const MapInput in = read_input(live);
  std::map<std::string, Point> by_id;
  for (const auto& p : in.points) by_id.emplace(p.id, p);
  const Frame f = fit_frame(in);

  Svg svg;
  svg.raw("<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
  svg.raw("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + fixed(kWidth, 0) +
          "\" height=\"" + fixed(kHeight, 0) + "\" viewBox=\"0 0 " + fixed(kWidth, 0) + " " +
          fixed(kHeight, 0) + "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">");
  svg.raw("<title>" + xml("fieldtrack calibration " + in.id) + "</title>");
  svg.raw("<defs><clipPath id=\"map-area\"><rect x=\"" + fixed(kMapLeft, 0) + "\" y=\"" + fixed(kMapTop, 0) +
          "\" width=\"" + fixed(kMapWidth, 0) + "\" height=\"" + fixed(kMapHeight, 0) +
          "\"/></clipPath></defs>");
  svg.raw("<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
  svg.raw("<rect x=\"" + fixed(kMapLeft, 0) + "\" y=\"" + fixed(kMapTop, 0) + "\" width=\"" +
          fixed(kMapWidth, 0) + "\" height=\"" + fixed(kMapHeight, 0) +
          "\" fill=\"#f7f7f2\" stroke=\"#ccc\"/>");
  draw_header(svg, in);
  const bool point_line = draw_centerline(svg, in, f);
  draw_sight_lines(svg, in, f, by_id);
  const auto ellipse = draw_station(svg, in, f);
  draw_points(svg, in, f);
  draw_scale(svg, f);
  draw_panel(svg, in, ellipse, point_line);
  svg.raw("</svg>");
  return svg.str();
}

}  // namespace fieldtrack::cli
