// A small SVG writer: the markup of the service's plots, with every piece of text escaped and
// every coordinate written with a fixed number of decimals (so a plot's bytes depend only on its
// data, and a test can read the points back).
#pragma once

#include <string>
#include <string_view>

namespace shearbox::plots {

// Text for XML character data and attribute values: & < > " ' replaced by entities.
std::string escape_xml(std::string_view text);
// v with at most `decimals` decimals, trailing zeros dropped ("1.5", "-0.25", "3").
std::string fixed(double v, int decimals = 2);

// One SVG document of width x height user units (pixels at 100 %), scaled by its viewBox. The
// methods append elements; `attrs` is extra attribute markup written as given (callers pass
// constants or numbers, never user text).
class Svg {
 public:
  Svg(double width, double height, std::string_view title);
  void line(double x1, double y1, double x2, double y2, std::string_view attrs);
  void rect(double x, double y, double w, double h, std::string_view attrs);
  void circle(double cx, double cy, double r, std::string_view attrs);
  // `anchor`: start, middle or end; `rotate` in degrees about (x, y).
  void text(double x, double y, std::string_view content, std::string_view attrs,
            std::string_view anchor = "start", double rotate = 0.0);
  void path(const std::string& d, std::string_view attrs);
  void open_group(std::string_view attrs);
  void close_group();
  std::string finish();

 private:
  std::string out_;
};

// Appends "M x y" or "L x y" to a path's d attribute (2 decimals: 0.01 px).
void path_point(std::string& d, bool move, double x, double y);

}  // namespace shearbox::plots
