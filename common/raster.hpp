#pragma once
/// A tiny RGB raster for top-down figures of a mine plan, and its PNG encoding.
///
/// Pixel convention (every function below): coordinates are in pixels, x to the right, y down.
/// Pixel (i, j) is the unit square [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5).
/// A filled shape (polygon, circle, thick line) covers exactly the pixels whose centre lies
/// inside it; a centre lying exactly on the boundary counts when the boundary is a left or top
/// edge and not when it is a right or bottom edge (half-open, "top-left" rule). So the polygon
/// (0,0)-(w,0)-(w,h)-(0,h) covers a w x h image exactly, and integer-aligned shapes never tie.
/// A one-pixel line sets the pixel containing each sample point along it (floor of x and y).
/// Everything is clipped to the image; non-finite coordinates (or segments so long that their
/// length overflows a double) draw nothing.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/geometry.hpp"

namespace mineloop {

/// An 8-bit-per-channel colour.
struct Rgb {
  std::uint8_t r, g, b;

  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// A width x height RGB image, row-major, row 0 at the top.
class Image {
 public:
  /// All pixels start as `background`. Throws std::invalid_argument on a negative size or one
  /// too large to address. A 0 x 0 image is valid (but cannot be encoded as PNG). [px]
  Image(int width, int height, Rgb background);

  int width() const { return width_; }    ///< [px]
  int height() const { return height_; }  ///< [px]

  /// Row-major RGB, 3 bytes per pixel, row 0 at the top, no row padding.
  const std::vector<std::uint8_t>& pixels() const { return pixels_; }

  /// Whether (x, y) addresses a pixel of the image.
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  /// Sets pixel (x, y); does nothing when it is outside the image.
  void set(int x, int y, Rgb c);

  /// The colour of pixel (x, y). Throws std::out_of_range when it is outside the image.
  Rgb at(int x, int y) const;

  /// Mixes `c` into pixel (x, y): new = old * (1 - alpha) + c * alpha, rounded to nearest.
  /// alpha is clamped to [0, 1] (NaN counts as 0); outside pixels are ignored.
  void blend(int x, int y, Rgb c, double alpha);

 private:
  int width_;
  int height_;
  std::vector<std::uint8_t> pixels_;
};

/// A straight segment from a to b. thickness <= 1 (or NaN) draws a one-pixel-wide,
/// 8-connected line through the pixels containing the points of the segment, both endpoints
/// included; thickness > 1 fills the round-capped stroke of that width (every pixel whose centre
/// is within thickness / 2 of the segment, half-open rule). [px]
void drawLine(Image& image, const Vec2& a, const Vec2& b, Rgb c, double thickness = 1.0);

/// Fills a polygon (vertices in order, not closed, either orientation; concave and
/// self-intersecting outlines are fine) by scanlines through pixel centres with the even-odd
/// rule. Fewer than 3 vertices, or any non-finite vertex, draw nothing. [px]
void fillPolygon(Image& image, const Polygon2& polygon, Rgb c);

/// Draws the segments between consecutive points with drawLine, plus last-to-first when
/// `closed`. One point draws a dot; none draws nothing. [px]
void drawPolyline(Image& image, const std::vector<Vec2>& points, Rgb c, double thickness,
                  bool closed);

/// Fills the disc of radius r around `centre`: every pixel whose centre is inside it, plus
/// always the pixel containing `centre` so that a tiny disc still marks its spot. r <= 0 or NaN
/// draws nothing. [px]
void fillCircle(Image& image, const Vec2& centre, double r, Rgb c);

/// Draws a ring of the given thickness (at least 1) centred on the circle of radius r: the
/// pixels whose centre lies between r - thickness / 2 and r + thickness / 2 from `centre`. [px]
void drawCircle(Image& image, const Vec2& centre, double r, Rgb c, double thickness = 1.0);

/// Glyph metrics of the built-in 5x7 font at scale 1. [px]
inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;

/// Draws one line of text with the built-in 5x7 bitmap font; each font dot is a
/// scale x scale block and glyphs advance 6 * scale pixels. `top_left` is the top-left
/// corner of the first glyph, rounded to the nearest pixel corner. Covers 0-9, A-Z, a-z (drawn
/// as upper case), space and . , : ; - + = / ( ) # %; any other byte (including each byte of
/// a UTF-8 sequence) draws a small box. scale < 1 is treated as 1. [px]
void drawText(Image& image, const Vec2& top_left, std::string_view text, Rgb c, int scale = 1);

/// Width that drawText advances over `text`: 6 * scale per byte, including the blank column
/// after the last glyph. scale < 1 is treated as 1. [px]
int textWidth(std::string_view text, int scale = 1);

/// Encodes the image as an 8-bit RGB, non-interlaced PNG in memory. Deterministic: no time or
/// text chunks, fixed compression level and filters, so equal images give equal bytes.
/// Throws std::runtime_error when libpng fails (e.g. on a 0 x 0 image).
std::string encodePng(const Image& image);

/// Decodes a PNG held in memory; any colour type or bit depth is converted to 8-bit RGB (alpha
/// is dropped). Throws std::runtime_error on data that is not a valid PNG (bad signature,
/// truncation, CRC or zlib errors) or that would decode to more than 2^26 pixels.
Image decodePng(std::string_view bytes);

}  // namespace mineloop
