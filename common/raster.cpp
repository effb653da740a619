#include "common/raster.hpp"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace mineloop {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool isFinite(const Vec2& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y());
}

/// Fills, in row j, the pixels whose centre x (i + 0.5) lies in [lo, hi). Safe for any lo, hi,
/// including infinities and NaN.
void fillSpan(Image& image, int j, double lo, double hi, Rgb c) {
  double first = std::ceil(lo - 0.5);
  double last = std::ceil(hi - 0.5) - 1.0;
  first = std::max(first, 0.0);
  last = std::min(last, static_cast<double>(image.width()) - 1.0);
  if (!(first <= last)) return;  // also rejects NaN
  const int i1 = static_cast<int>(last);
  for (int i = static_cast<int>(first); i <= i1; ++i) image.set(i, j, c);
}

/// The image rows whose centre y (j + 0.5) lies in [lo, hi), as [*j0, *j1]; false if none.
bool rowRange(const Image& image, double lo, double hi, int* j0, int* j1) {
  double first = std::ceil(lo - 0.5);
  double last = std::ceil(hi - 0.5) - 1.0;
  first = std::max(first, 0.0);
  last = std::min(last, static_cast<double>(image.height()) - 1.0);
  if (!(first <= last)) return false;
  *j0 = static_cast<int>(first);
  *j1 = static_cast<int>(last);
  return true;
}

/// Sets the pixel containing the point (x, y), if it is in the image.
void setContaining(Image& image, double x, double y, Rgb c) {
  if (x >= 0.0 && y >= 0.0 && x < image.width() && y < image.height()) {
    image.set(static_cast<int>(x), static_cast<int>(y), c);
  }
}

/// Narrows [*lo, *hi] to the u with p <= k * u + m <= q.
void constrain(double k, double m, double p, double q, double* lo, double* hi) {
  if (k == 0.0) {
    if (m < p || m > q) {
      *lo = kInf;
      *hi = -kInf;
    }
    return;
  }
  const double u1 = (p - m) / k;
  const double u2 = (q - m) / k;
  *lo = std::max(*lo, std::min(u1, u2));
  *hi = std::min(*hi, std::max(u1, u2));
}

/// One-pixel, 8-connected line: samples the segment at most one pixel apart in x and y and
/// sets the pixel containing each sample. The segment is first clipped to a box one pixel
/// larger than the image so that the number of samples stays bounded.
void drawHairline(Image& image, const Vec2& a, const Vec2& b, Rgb c) {
  const Vec2 d = b - a;
  double t0 = 0.0;
  double t1 = 1.0;
  // Liang-Barsky: keep the t with p * t <= q.
  auto clip = [&t0, &t1](double p, double q) {
    if (p == 0.0) return q >= 0.0;
    const double t = q / p;
    if (p < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  const double xmin = -1.0;
  const double ymin = -1.0;
  const double xmax = image.width() + 1.0;
  const double ymax = image.height() + 1.0;
  if (!clip(-d.x(), a.x() - xmin) || !clip(d.x(), xmax - a.x()) || !clip(-d.y(), a.y() - ymin) ||
      !clip(d.y(), ymax - a.y()) || t0 > t1) {
    return;
  }
  const Vec2 p0 = t0 > 0.0 ? Vec2(a + t0 * d) : a;
  const Vec2 p1 = t1 < 1.0 ? Vec2(a + t1 * d) : b;
  const Vec2 e = p1 - p0;
  const double steps = std::ceil(std::max(std::abs(e.x()), std::abs(e.y())));
  // After clipping at most about width + height; anything else (NaN) is a degenerate input.
  if (!(steps <= 2.0 * (xmax + ymax))) return;
  const int n = static_cast<int>(steps);
  for (int i = 0; i < n; ++i) {
    setContaining(image, p0.x() + e.x() * i / n, p0.y() + e.y() * i / n, c);
  }
  setContaining(image, p1.x(), p1.y(), c);
}

/// The pixels whose centre is within r of the segment a-b (a round-capped stroke).
void fillCapsule(Image& image, const Vec2& a, const Vec2& b, double r, Rgb c) {
  int j0 = 0;
  int j1 = 0;
  if (!rowRange(image, std::min(a.y(), b.y()) - r, std::max(a.y(), b.y()) + r, &j0, &j1)) return;
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  const double half_width = r * std::sqrt(len2);  // |cross(d, p - a)| <= r |d|
  const double r2 = r * r;
  for (int j = j0; j <= j1; ++j) {
    const double y = j + 0.5;
    double lo = kInf;
    double hi = -kInf;
    for (const Vec2* end : {&a, &b}) {
      const double dy = y - end->y();
      if (dy * dy <= r2) {
        const double h = std::sqrt(r2 - dy * dy);
        lo = std::min(lo, end->x() - h);
        hi = std::max(hi, end->x() + h);
      }
    }
    if (len2 > 0.0) {
      // The band between the end caps, in u = x - a.x: 0 <= (p - a).d <= |d|^2 and
      // |d.x (y - a.y) - d.y u| <= r |d|.
      const double dy = y - a.y();
      double ulo = -kInf;
      double uhi = kInf;
      constrain(d.x(), dy * d.y(), 0.0, len2, &ulo, &uhi);
      constrain(-d.y(), d.x() * dy, -half_width, half_width, &ulo, &uhi);
      if (ulo <= uhi) {
        lo = std::min(lo, a.x() + ulo);
        hi = std::max(hi, a.x() + uhi);
      }
    }
    // The capsule is convex, so the union of the three row intervals is one interval.
    fillSpan(image, j, lo, hi, c);
  }
}

// ---- font ----------------------------------------------------------------------------------

struct Glyph {
  char ch;
  std::array<std::uint8_t, kGlyphHeight> rows;  ///< top to bottom; bit 4 is the left column
};

constexpr Glyph kFont[] = {
    {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
    {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
    {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {';', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'#', {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}},
    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
};

/// Drawn for any byte the font does not cover.
constexpr std::array<std::uint8_t, kGlyphHeight> kBoxGlyph = {0x00, 0x1F, 0x11, 0x11,
                                                              0x11, 0x1F, 0x00};

const std::array<std::uint8_t, kGlyphHeight>& glyphFor(char ch) {
  if (ch >= 'a' && ch <= 'z') ch = static_cast<char>(ch - 'a' + 'A');
  for (const Glyph& g : kFont) {
    if (g.ch == ch) return g.rows;
  }
  return kBoxGlyph;
}

/// Scale clamp: keeps every position computation well inside 64-bit range.
int clampScale(int scale) {
  return std::clamp(scale, 1, 1 << 16);
}

// ---- PNG ---------------------------------------------------------------------------------
// libpng reports errors by longjmp. Each function below that calls setjmp holds only trivially
// destructible locals, and no C++ frame with live non-trivial objects lies between it and the
// longjmp (the callbacks catch their own exceptions before calling png_error), so the jump
// never skips a destructor. The png structs are owned by a guard in the (non-jumping) caller.

/// Where libpng's error handler leaves its message; no allocation, so it cannot throw.
struct PngErrorState {
  char message[256] = "unknown libpng error";
};

[[noreturn]] void onPngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  if (state != nullptr) {
    // Bounded copy into the fixed buffer (formats nothing, prints nothing).
    const char* text = message != nullptr ? message : "unknown libpng error";
    std::size_t n = 0;
    for (; n + 1 < sizeof(state->message) && text[n] != '\0'; ++n) state->message[n] = text[n];
    state->message[n] = '\0';
  }
  png_longjmp(png, 1);
}

void onPngWarning(png_structp /*png*/, png_const_charp /*message*/) {}  // library: no printing

void writeToString(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  bool failed = false;
  try {
    out->append(reinterpret_cast<const char*>(data), length);
  } catch (...) {
    failed = true;
  }
  if (failed) png_error(png, "out of memory while writing PNG");
}

void flushNothing(png_structp /*png*/) {}

bool writePng(png_structp png, png_infop info, const Image* image, std::string* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, out, writeToString, flushNothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image->width()),
               static_cast<png_uint_32>(image->height()), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_ALL_FILTERS);
  png_write_info(png, info);
  const std::uint8_t* row = image->pixels().data();
  const std::size_t stride = static_cast<std::size_t>(image->width()) * 3;
  for (int y = 0; y < image->height(); ++y) {
    png_write_row(png, const_cast<png_bytep>(row + stride * static_cast<std::size_t>(y)));
  }
  png_write_end(png, nullptr);
  return true;
}

struct PngWriteGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngWriteGuard() = default;
  PngWriteGuard(const PngWriteGuard&) = delete;
  PngWriteGuard& operator=(const PngWriteGuard&) = delete;
  ~PngWriteGuard() {
    if (png != nullptr) png_destroy_write_struct(&png, &info);
  }
};

struct PngReadGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngReadGuard() = default;
  PngReadGuard(const PngReadGuard&) = delete;
  PngReadGuard& operator=(const PngReadGuard&) = delete;
  ~PngReadGuard() {
    if (png != nullptr) png_destroy_read_struct(&png, &info, nullptr);
  }
};

struct PngSource {
  const unsigned char* data;
  std::size_t size;
  std::size_t pos;
};

void readFromMemory(png_structp png, png_bytep out, png_size_t length) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (length > src->size - src->pos) png_error(png, "truncated PNG data");
  std::memcpy(out, src->data + src->pos, length);
  src->pos += length;
}

struct PngHeader {
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  png_size_t rowbytes = 0;
  int channels = 0;
  int bit_depth = 0;
};

/// Reads the header and sets up conversion of any PNG to 8-bit RGB.
bool readPngHeader(png_structp png, png_infop info, PngSource* src, PngHeader* header) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, src, readFromMemory);
  png_set_user_limits(png, 1u << 20, 1u << 20);
  png_read_info(png, info);
  const int color_type = png_get_color_type(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  if (bit_depth == 16) png_set_scale_16(png);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if ((color_type & PNG_COLOR_MASK_COLOR) == 0) png_set_gray_to_rgb(png);
  png_set_strip_alpha(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  header->width = png_get_image_width(png, info);
  header->height = png_get_image_height(png, info);
  header->rowbytes = png_get_rowbytes(png, info);
  header->channels = png_get_channels(png, info);
  header->bit_depth = png_get_bit_depth(png, info);
  return true;
}

bool readPngRows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

constexpr std::size_t kMaxDecodePixels = std::size_t{1} << 26;

}  // namespace

// ---- Image ---------------------------------------------------------------------------------

Image::Image(int width, int height, Rgb background) : width_(width), height_(height) {
  if (width < 0 || height < 0) throw std::invalid_argument("Image: negative size");
  const auto w = static_cast<std::size_t>(width);
  const auto h = static_cast<std::size_t>(height);
  if (h != 0 && w > std::numeric_limits<std::size_t>::max() / 3 / h) {
    throw std::invalid_argument("Image: size too large");
  }
  pixels_.resize(w * h * 3);
  for (std::size_t i = 0; i < pixels_.size(); i += 3) {
    pixels_[i] = background.r;
    pixels_[i + 1] = background.g;
    pixels_[i + 2] = background.b;
  }
}

void Image::set(int x, int y, Rgb c) {
  if (!inside(x, y)) return;
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                         static_cast<std::size_t>(x)) *
                        3;
  pixels_[i] = c.r;
  pixels_[i + 1] = c.g;
  pixels_[i + 2] = c.b;
}

Rgb Image::at(int x, int y) const {
  if (!inside(x, y)) throw std::out_of_range("Image::at: pixel outside the image");
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                         static_cast<std::size_t>(x)) *
                        3;
  return Rgb{pixels_[i], pixels_[i + 1], pixels_[i + 2]};
}

void Image::blend(int x, int y, Rgb c, double alpha) {
  if (!inside(x, y)) return;
  if (!(alpha > 0.0)) return;  // also NaN
  alpha = std::min(alpha, 1.0);
  const Rgb old = at(x, y);
  auto mix = [alpha](std::uint8_t from, std::uint8_t to) {
    return static_cast<std::uint8_t>(std::lround(from + (to - from) * alpha));
  };
  set(x, y, Rgb{mix(old.r, c.r), mix(old.g, c.g), mix(old.b, c.b)});
}

// ---- drawing -------------------------------------------------------------------------------

void drawLine(Image& image, const Vec2& a, const Vec2& b, Rgb c, double thickness) {
  if (!isFinite(a) || !isFinite(b) || !isFinite(Vec2(b - a))) return;
  if (!(thickness > 1.0)) {
    drawHairline(image, a, b, c);
    return;
  }
  // Wider than the image's diagonal covers it all anyway; keeps the arithmetic finite.
  const double limit = 4.0 * (static_cast<double>(image.width()) + image.height() + 1.0);
  fillCapsule(image, a, b, 0.5 * std::min(thickness, limit + (b - a).norm()), c);
}

void fillPolygon(Image& image, const Polygon2& polygon, Rgb c) {
  const std::size_t n = polygon.size();
  if (n < 3) return;
  double ymin = kInf;
  double ymax = -kInf;
  for (const Vec2& p : polygon) {
    if (!isFinite(p)) return;
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  int j0 = 0;
  int j1 = 0;
  if (!rowRange(image, ymin, ymax, &j0, &j1)) return;
  std::vector<double> xs;
  for (int j = j0; j <= j1; ++j) {
    const double y = j + 0.5;
    xs.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2* lo = &polygon[k];
      const Vec2* hi = &polygon[(k + 1) % n];
      if (lo->y() > hi->y()) std::swap(lo, hi);
      // Half-open in y: an edge counts for rows with lo.y <= y < hi.y; horizontal edges never.
      if (lo->y() <= y && y < hi->y()) {
        xs.push_back(lo->x() + (y - lo->y()) * (hi->x() - lo->x()) / (hi->y() - lo->y()));
      }
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) fillSpan(image, j, xs[k], xs[k + 1], c);
  }
}

void drawPolyline(Image& image, const std::vector<Vec2>& points, Rgb c, double thickness,
                  bool closed) {
  const std::size_t n = points.size();
  if (n == 0) return;
  if (n == 1) {
    drawLine(image, points[0], points[0], c, thickness);
    return;
  }
  for (std::size_t k = 0; k + 1 < n; ++k) drawLine(image, points[k], points[k + 1], c, thickness);
  if (closed && n > 2) drawLine(image, points[n - 1], points[0], c, thickness);
}

void fillCircle(Image& image, const Vec2& centre, double r, Rgb c) {
  if (!isFinite(centre) || !(r > 0.0)) return;
  int j0 = 0;
  int j1 = 0;
  if (rowRange(image, centre.y() - r, centre.y() + r, &j0, &j1)) {
    const double r2 = r * r;
    for (int j = j0; j <= j1; ++j) {
      const double dy = j + 0.5 - centre.y();
      const double h = std::sqrt(std::max(0.0, r2 - dy * dy));
      fillSpan(image, j, centre.x() - h, centre.x() + h, c);
    }
  }
  setContaining(image, centre.x(), centre.y(), c);
}

void drawCircle(Image& image, const Vec2& centre, double r, Rgb c, double thickness) {
  if (!isFinite(centre) || !(r >= 0.0)) return;
  const double half = 0.5 * (thickness > 1.0 ? thickness : 1.0);
  const double outer = r + half;
  const double inner = r - half;
  int j0 = 0;
  int j1 = 0;
  if (!rowRange(image, centre.y() - outer, centre.y() + outer, &j0, &j1)) return;
  const double outer2 = outer * outer;
  const double inner2 = inner > 0.0 ? inner * inner : 0.0;
  for (int j = j0; j <= j1; ++j) {
    const double dy = j + 0.5 - centre.y();
    const double dy2 = dy * dy;
    const double ho = std::sqrt(std::max(0.0, outer2 - dy2));
    if (dy2 < inner2) {
      const double hi = std::sqrt(inner2 - dy2);
      fillSpan(image, j, centre.x() - ho, centre.x() - hi, c);
      fillSpan(image, j, centre.x() + hi, centre.x() + ho, c);
    } else {
      fillSpan(image, j, centre.x() - ho, centre.x() + ho, c);
    }
  }
}

void drawText(Image& image, const Vec2& top_left, std::string_view text, Rgb c, int scale) {
  if (!isFinite(top_left) || text.empty()) return;
  const std::int64_t s = clampScale(scale);
  const double bound = 1e12;  // far beyond any image; keeps the casts below defined
  const auto x0 =
      static_cast<std::int64_t>(std::floor(std::clamp(top_left.x() + 0.5, -bound, bound)));
  const auto y0 =
      static_cast<std::int64_t>(std::floor(std::clamp(top_left.y() + 0.5, -bound, bound)));
  const std::int64_t w = image.width();
  const std::int64_t h = image.height();
  if (y0 >= h || y0 + kGlyphHeight * s <= 0) return;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const std::int64_t gx = x0 + static_cast<std::int64_t>(k) * kGlyphAdvance * s;
    if (gx >= w) break;
    if (gx + kGlyphWidth * s <= 0) continue;
    const auto& rows = glyphFor(text[k]);
    for (int row = 0; row < kGlyphHeight; ++row) {
      for (int col = 0; col < kGlyphWidth; ++col) {
        if ((rows[static_cast<std::size_t>(row)] & (0x10 >> col)) == 0) continue;
        // One font dot: the block [bx, bx + s) x [by, by + s), clipped to the image.
        const std::int64_t bx = gx + col * s;
        const std::int64_t by = y0 + row * s;
        const std::int64_t xa = std::max<std::int64_t>(bx, 0);
        const std::int64_t xb = std::min<std::int64_t>(bx + s, w);
        const std::int64_t ya = std::max<std::int64_t>(by, 0);
        const std::int64_t yb = std::min<std::int64_t>(by + s, h);
        for (std::int64_t y = ya; y < yb; ++y) {
          for (std::int64_t x = xa; x < xb; ++x) {
            image.set(static_cast<int>(x), static_cast<int>(y), c);
          }
        }
      }
    }
  }
}

int textWidth(std::string_view text, int scale) {
  const auto width = static_cast<long double>(text.size()) * kGlyphAdvance * clampScale(scale);
  if (width >= static_cast<long double>(std::numeric_limits<int>::max())) {
    return std::numeric_limits<int>::max();
  }
  return static_cast<int>(width);
}

// ---- PNG -----------------------------------------------------------------------------------

std::string encodePng(const Image& image) {
  if (image.width() == 0 || image.height() == 0) {
    throw std::runtime_error("encodePng: a PNG cannot have zero width or height");
  }
  PngErrorState error;
  PngWriteGuard guard;
  guard.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, onPngError, onPngWarning);
  if (guard.png == nullptr) throw std::runtime_error("encodePng: png_create_write_struct failed");
  guard.info = png_create_info_struct(guard.png);
  if (guard.info == nullptr) throw std::runtime_error("encodePng: png_create_info_struct failed");
  std::string out;
  if (!writePng(guard.png, guard.info, &image, &out)) {
    throw std::runtime_error(std::string("encodePng: ") + error.message);
  }
  return out;
}

Image decodePng(std::string_view bytes) {
  constexpr std::size_t kSignatureBytes = 8;
  if (bytes.size() < kSignatureBytes ||
      png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, kSignatureBytes) != 0) {
    throw std::runtime_error("decodePng: not a PNG (bad signature)");
  }
  PngErrorState error;
  PngReadGuard guard;
  guard.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, onPngError, onPngWarning);
  if (guard.png == nullptr) throw std::runtime_error("decodePng: png_create_read_struct failed");
  guard.info = png_create_info_struct(guard.png);
  if (guard.info == nullptr) throw std::runtime_error("decodePng: png_create_info_struct failed");

  PngSource src{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0};
  PngHeader header;
  if (!readPngHeader(guard.png, guard.info, &src, &header)) {
    throw std::runtime_error(std::string("decodePng: ") + error.message);
  }
  const std::size_t w = header.width;
  const std::size_t h = header.height;
  if (w == 0 || h == 0 || w > kMaxDecodePixels || h > kMaxDecodePixels / w) {
    throw std::runtime_error("decodePng: image too large");
  }
  if (header.channels != 3 || header.bit_depth != 8 || header.rowbytes != w * 3) {
    throw std::runtime_error("decodePng: could not convert the PNG to 8-bit RGB");
  }
  std::vector<std::uint8_t> buffer(w * h * 3);
  std::vector<png_bytep> rows(h);
  for (std::size_t y = 0; y < h; ++y) rows[y] = buffer.data() + y * w * 3;
  if (!readPngRows(guard.png, guard.info, rows.data())) {
    throw std::runtime_error(std::string("decodePng: ") + error.message);
  }

  Image image(static_cast<int>(w), static_cast<int>(h), Rgb{0, 0, 0});
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      const std::uint8_t* p = rows[y] + x * 3;
      image.set(static_cast<int>(x), static_cast<int>(y), Rgb{p[0], p[1], p[2]});
    }
  }
  return image;
}

}  // namespace mineloop
