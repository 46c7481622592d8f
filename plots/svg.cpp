#include "plots/svg.hpp"

#include <charconv>
#include <cmath>

namespace shearbox::plots {

std::string escape_xml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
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
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "0";
  char buf[64];
  const auto [end, ec] =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  std::string s(buf, ec == std::errc() ? end : buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

namespace {

// name="value" and a space, appended piecewise: GCC 12 warns falsely (-Wrestrict) on chains of
// std::string operator+ with temporaries.
void attr(std::string& out, std::string_view name, std::string_view value) {
  out += name;
  out += "=\"";
  out += value;
  out += "\" ";
}

void number_attr(std::string& out, std::string_view name, double v) { attr(out, name, fixed(v)); }

}  // namespace

Svg::Svg(double width, double height, std::string_view title) {
  const std::string w = fixed(width), h = fixed(height);
  out_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg ";
  attr(out_, "xmlns", "http://www.w3.org/2000/svg");
  attr(out_, "width", w);
  attr(out_, "height", h);
  std::string box = "0 0 ";
  box += w;
  box += ' ';
  box += h;
  attr(out_, "viewBox", box);
  attr(out_, "font-family", "DejaVu Sans, Arial, Helvetica, sans-serif");
  out_ += "font-size=\"13\">\n<title>";
  out_ += escape_xml(title);
  out_ += "</title>\n";
  rect(0.0, 0.0, width, height, "fill=\"#ffffff\"");
}

void Svg::line(double x1, double y1, double x2, double y2, std::string_view attrs) {
  out_ += "<line ";
  number_attr(out_, "x1", x1);
  number_attr(out_, "y1", y1);
  number_attr(out_, "x2", x2);
  number_attr(out_, "y2", y2);
  out_ += attrs;
  out_ += "/>\n";
}

void Svg::rect(double x, double y, double w, double h, std::string_view attrs) {
  out_ += "<rect ";
  number_attr(out_, "x", x);
  number_attr(out_, "y", y);
  number_attr(out_, "width", w);
  number_attr(out_, "height", h);
  out_ += attrs;
  out_ += "/>\n";
}

void Svg::circle(double cx, double cy, double r, std::string_view attrs) {
  out_ += "<circle ";
  number_attr(out_, "cx", cx);
  number_attr(out_, "cy", cy);
  number_attr(out_, "r", r);
  out_ += attrs;
  out_ += "/>\n";
}

void Svg::text(double x, double y, std::string_view content, std::string_view attrs,
               std::string_view anchor, double rotate) {
  out_ += "<text ";
  number_attr(out_, "x", x);
  number_attr(out_, "y", y);
  attr(out_, "text-anchor", anchor);
  if (rotate != 0.0) {
    std::string t = "rotate(";
    t += fixed(rotate);
    t += ' ';
    t += fixed(x);
    t += ' ';
    t += fixed(y);
    t += ')';
    attr(out_, "transform", t);
  }
  out_ += attrs;
  out_ += ">";
  out_ += escape_xml(content);
  out_ += "</text>\n";
}

void Svg::path(const std::string& d, std::string_view attrs) {
  if (d.empty()) return;
  out_ += "<path ";
  attr(out_, "d", d);
  out_ += attrs;
  out_ += "/>\n";
}

void Svg::open_group(std::string_view attrs) {
  out_ += "<g ";
  out_ += attrs;
  out_ += ">\n";
}

void Svg::close_group() { out_ += "</g>\n"; }

std::string Svg::finish() {
  out_ += "</svg>\n";
  return std::move(out_);
}

void path_point(std::string& d, bool move, double x, double y) {
  if (!d.empty()) d += ' ';
  d += move ? "M" : "L";
  d += fixed(x);
  d += ' ';
  d += fixed(y);
}

}  // namespace shearbox::plots
