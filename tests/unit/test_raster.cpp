#include "common/raster.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mineloop {
namespace {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kRed{200, 30, 20};

/// Number of pixels that differ from `background`.
int countNot(const Image& image, Rgb background) {
  int count = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) count += image.at(x, y) == background ? 0 : 1;
  }
  return count;
}

Polygon2 rectangle(double x0, double y0, double x1, double y1) {
  return {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
}

TEST(RasterImage, SetAtAndBounds) {
  Image image(4, 3, kWhite);
  EXPECT_EQ(image.width(), 4);
  EXPECT_EQ(image.height(), 3);
  EXPECT_EQ(image.pixels().size(), 4u * 3u * 3u);
  image.set(1, 2, kRed);
  EXPECT_EQ(image.at(1, 2), kRed);
  // Row-major, 3 bytes per pixel, row 0 at the top.
  const std::size_t i = (2 * 4 + 1) * 3;
  EXPECT_EQ(image.pixels()[i], kRed.r);
  EXPECT_EQ(image.pixels()[i + 1], kRed.g);
  EXPECT_EQ(image.pixels()[i + 2], kRed.b);
  image.set(-1, 0, kRed);
  image.set(4, 0, kRed);
  image.set(0, 3, kRed);
  EXPECT_EQ(countNot(image, kWhite), 1);
  EXPECT_THROW(image.at(4, 0), std::out_of_range);
  EXPECT_THROW(image.at(0, -1), std::out_of_range);
  EXPECT_THROW(Image(-1, 2, kWhite), std::invalid_argument);
}

TEST(RasterImage, Blend) {
  Image image(2, 1, kWhite);
  image.blend(0, 0, kBlack, 0.5);
  EXPECT_EQ(image.at(0, 0), (Rgb{128, 128, 128}));  // 127.5 rounds to 128
  image.blend(1, 0, kBlack, 2.0);                   // clamped to 1
  EXPECT_EQ(image.at(1, 0), kBlack);
  image.blend(1, 0, kWhite, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(image.at(1, 0), kBlack);
  image.blend(5, 5, kBlack, 0.5);  // outside: ignored
}

// Convention: pixel (i, j) is the square [i, i+1) x [j, j+1), centre (i + 0.5, j + 0.5); a pixel
// is filled when its centre is inside, left/top edges inclusive, right/bottom exclusive.
TEST(RasterFill, AxisAlignedRectangleCoversExactPixels) {
  Image image(12, 12, kWhite);
  fillPolygon(image, rectangle(2, 3, 7, 8), kRed);
  EXPECT_EQ(countNot(image, kWhite), 25);
  for (int y = 0; y < 12; ++y) {
    for (int x = 0; x < 12; ++x) {
      const bool expected = x >= 2 && x < 7 && y >= 3 && y < 8;
      EXPECT_EQ(image.at(x, y) == kRed, expected) << x << "," << y;
    }
  }
}

TEST(RasterFill, PixelCentreConvention) {
  // Edges at 2.4 / 7.4 in x and 3.6 / 8.6 in y: centres 2.5..6.5 and 4.5..8.5 are inside.
  Image image(12, 12, kWhite);
  fillPolygon(image, rectangle(2.4, 3.6, 7.4, 8.6), kRed);
  EXPECT_EQ(countNot(image, kWhite), 25);
  EXPECT_EQ(image.at(2, 4), kRed);
  EXPECT_EQ(image.at(6, 8), kRed);
  EXPECT_EQ(image.at(2, 3), kWhite);  // centre y 3.5 < 3.6
  EXPECT_EQ(image.at(7, 4), kWhite);  // centre x 7.5 > 7.4
  EXPECT_EQ(image.at(1, 4), kWhite);  // centre x 1.5 < 2.4

  // Centres exactly on an edge: left/top count, right/bottom do not.
  Image tie(6, 6, kWhite);
  fillPolygon(tie, rectangle(1.5, 1.5, 3.5, 3.5), kRed);
  EXPECT_EQ(countNot(tie, kWhite), 4);
  EXPECT_EQ(tie.at(1, 1), kRed);
  EXPECT_EQ(tie.at(2, 2), kRed);
  EXPECT_EQ(tie.at(3, 3), kWhite);

  // The polygon (0,0)-(w,h) covers the whole image.
  Image full(7, 5, kWhite);
  fillPolygon(full, rectangle(0, 0, 7, 5), kRed);
  EXPECT_EQ(countNot(full, kWhite), 35);
}

TEST(RasterFill, OrientationDoesNotMatter) {
  Image ccw(16, 16, kWhite);
  Image cw(16, 16, kWhite);
  const Polygon2 tri = {Vec2(1.2, 1.7), Vec2(14.3, 4.1), Vec2(5.6, 13.9)};
  const Polygon2 rev = {tri[2], tri[1], tri[0]};
  fillPolygon(ccw, tri, kRed);
  fillPolygon(cw, rev, kRed);
  EXPECT_EQ(ccw.pixels(), cw.pixels());
  EXPECT_GT(countNot(ccw, kWhite), 0);
}

TEST(RasterFill, ConcaveLShapeArea) {
  // An L: a 10 x 10 square without its 6 x 6 top-right corner; area 64, placed off-grid.
  const double ox = 3.3;
  const double oy = 2.7;
  const Polygon2 ell = {Vec2(ox, oy),          Vec2(ox + 4, oy),       Vec2(ox + 4, oy + 6),
                        Vec2(ox + 10, oy + 6), Vec2(ox + 10, oy + 10), Vec2(ox, oy + 10)};
  ASSERT_NEAR(std::abs(signedArea(ell)), 64.0, 1e-9);
  Image image(20, 20, kWhite);
  fillPolygon(image, ell, kRed);
  const int count = countNot(image, kWhite);
  EXPECT_LE(std::abs(count - 64), 10) << count;  // within one pixel row (10 px wide)
  // The notch stays empty; both arms are filled.
  EXPECT_EQ(image.at(10, 5), kWhite);
  EXPECT_EQ(image.at(5, 5), kRed);
  EXPECT_EQ(image.at(10, 11), kRed);
  // Nothing outside the bounding box.
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) {
      if (image.at(x, y) == kRed) {
        EXPECT_TRUE(x + 0.5 >= ox && x + 0.5 < ox + 10 && y + 0.5 >= oy && y + 0.5 < oy + 10);
      }
    }
  }
}

TEST(RasterFill, DegenerateAndOffImagePolygons) {
  Image image(8, 8, kWhite);
  fillPolygon(image, {}, kRed);
  fillPolygon(image, {Vec2(1, 1), Vec2(5, 5)}, kRed);
  fillPolygon(image, rectangle(20, 20, 30, 30), kRed);
  fillPolygon(image, {Vec2(1, 1), Vec2(std::numeric_limits<double>::quiet_NaN(), 3), Vec2(5, 5)},
              kRed);
  EXPECT_EQ(countNot(image, kWhite), 0);
  fillPolygon(image, rectangle(-1e12, -1e12, 1e12, 1e12), kRed);
  EXPECT_EQ(countNot(image, kWhite), 64);
}

TEST(RasterLine, HorizontalHairlineSetsTenPixels) {
  Image image(20, 5, kWhite);
  drawLine(image, Vec2(0, 0), Vec2(9, 0), kRed, 1.0);
  EXPECT_EQ(countNot(image, kWhite), 10);
  for (int x = 0; x < 10; ++x) EXPECT_EQ(image.at(x, 0), kRed) << x;
  EXPECT_EQ(image.at(10, 0), kWhite);
}

TEST(RasterLine, DiagonalHairlineIsOnePixelPerColumn) {
  Image image(12, 12, kWhite);
  drawLine(image, Vec2(0, 0), Vec2(9, 9), kRed);
  EXPECT_EQ(countNot(image, kWhite), 10);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(image.at(i, i), kRed);
}

TEST(RasterLine, ShallowHairlineHasNoGaps) {
  Image image(30, 10, kWhite);
  drawLine(image, Vec2(1.2, 2.3), Vec2(25.7, 7.9), kRed);
  for (int x = 1; x <= 25; ++x) {
    int in_column = 0;
    for (int y = 0; y < 10; ++y) in_column += image.at(x, y) == kRed ? 1 : 0;
    EXPECT_EQ(in_column, 1) << x;
  }
}

TEST(RasterLine, ThicknessIsHonoured) {
  Image image(20, 12, kWhite);
  drawLine(image, Vec2(3, 5), Vec2(15, 5), kRed, 3.0);
  // The stroke spans y in [3.5, 6.5]: rows 3, 4, 5 (centre 6.5 is on the bottom edge: out).
  int in_column = 0;
  for (int y = 0; y < 12; ++y) in_column += image.at(9, y) == kRed ? 1 : 0;
  EXPECT_EQ(in_column, 3);
  EXPECT_EQ(image.at(9, 3), kRed);
  EXPECT_EQ(image.at(9, 5), kRed);
  EXPECT_EQ(image.at(9, 6), kWhite);
  // Round caps of radius 1.5: centre (2.5, 4.5) is 0.71 from (3, 5), (1.5, 4.5) is 1.58.
  EXPECT_EQ(image.at(2, 4), kRed);
  EXPECT_EQ(image.at(1, 4), kWhite);
  EXPECT_EQ(image.at(15, 4), kRed);
  EXPECT_EQ(image.at(16, 4), kWhite);

  // A vertical stroke of width 4 is exactly 4 pixels wide.
  Image vertical(20, 20, kWhite);
  drawLine(vertical, Vec2(10, 2), Vec2(10, 17), kRed, 4.0);
  int in_row = 0;
  for (int x = 0; x < 20; ++x) in_row += vertical.at(x, 9) == kRed ? 1 : 0;
  EXPECT_EQ(in_row, 4);
  EXPECT_EQ(vertical.at(8, 9), kRed);
  EXPECT_EQ(vertical.at(11, 9), kRed);

  // Area of a long diagonal stroke is close to length * thickness.
  Image diag(100, 100, kWhite);
  drawLine(diag, Vec2(10, 10), Vec2(90, 70), kRed, 5.0);
  const double expected = 100.0 * 5.0 + std::numbers::pi * 2.5 * 2.5;
  EXPECT_NEAR(countNot(diag, kWhite), expected, 0.05 * expected);
}

TEST(RasterLine, ClippedAndHugeLinesAreSafe) {
  Image image(16, 16, kWhite);
  drawLine(image, Vec2(-1e12, -1e12), Vec2(1e12, 1e12), kRed);
  EXPECT_EQ(countNot(image, kWhite), 16);
  Image thick(16, 16, kWhite);
  drawLine(thick, Vec2(-1e12, 8), Vec2(1e12, 8), kRed, 1e300);
  EXPECT_EQ(countNot(thick, kWhite), 256);
  Image none(16, 16, kWhite);
  drawLine(none, Vec2(100, 100), Vec2(200, 300), kRed, 3.0);
  drawLine(none, Vec2(-5, 3), Vec2(-50, 9), kRed);
  drawLine(none, Vec2(1, 1), Vec2(std::numeric_limits<double>::infinity(), 3), kRed);
  drawLine(none, Vec2(-1e308, -1e308), Vec2(1e308, 1e308), kRed);  // must not hang or crash
  drawLine(none, Vec2(-1e308, -1e308), Vec2(1e308, 1e308), kRed, 3.0);
}

TEST(RasterPolyline, OpenAndClosed) {
  Image open(12, 12, kWhite);
  const std::vector<Vec2> pts = {Vec2(1, 1), Vec2(9, 1), Vec2(9, 9)};
  drawPolyline(open, pts, kRed, 1.0, false);
  EXPECT_EQ(countNot(open, kWhite), 9 + 8);  // shared corner counted once
  EXPECT_EQ(open.at(5, 5), kWhite);
  Image closed(12, 12, kWhite);
  drawPolyline(closed, pts, kRed, 1.0, true);
  EXPECT_EQ(closed.at(5, 5), kRed);  // the closing diagonal
  EXPECT_GT(countNot(closed, kWhite), countNot(open, kWhite));
  Image dot(4, 4, kWhite);
  drawPolyline(dot, {Vec2(2.5, 2.5)}, kRed, 1.0, false);
  EXPECT_EQ(countNot(dot, kWhite), 1);
  drawPolyline(dot, {}, kRed, 1.0, true);
  EXPECT_EQ(countNot(dot, kWhite), 1);
}

TEST(RasterCircle, FilledAreaAndSymmetry) {
  Image image(41, 41, kWhite);
  // r = 12.3 keeps every span end off the pixel centres, so the half-open rule never breaks
  // the symmetry.
  fillCircle(image, Vec2(20.5, 20.5), 12.3, kRed);
  const double area = std::numbers::pi * 12.3 * 12.3;
  EXPECT_NEAR(countNot(image, kWhite), area, 0.03 * area);
  for (int y = 0; y < 41; ++y) {
    for (int x = 0; x < 41; ++x) {
      EXPECT_EQ(image.at(x, y), image.at(40 - x, y));
      EXPECT_EQ(image.at(x, y), image.at(y, x));
    }
  }
  // A tiny disc still marks the pixel containing its centre.
  Image tiny(5, 5, kWhite);
  fillCircle(tiny, Vec2(2.1, 3.9), 0.2, kRed);
  EXPECT_EQ(countNot(tiny, kWhite), 1);
  EXPECT_EQ(tiny.at(2, 3), kRed);
}

TEST(RasterCircle, PartlyOutsideIsClipped) {
  Image image(20, 20, kWhite);
  fillCircle(image, Vec2(0, 0), 5.0, kRed);  // a quarter disc inside
  const double quarter = std::numbers::pi * 25.0 / 4.0;
  EXPECT_NEAR(countNot(image, kWhite), quarter, 4.0);
  EXPECT_EQ(image.at(0, 0), kRed);
  EXPECT_EQ(image.at(5, 5), kWhite);

  Image ring(20, 20, kWhite);
  drawCircle(ring, Vec2(19, 10), 8.0, kRed, 2.0);
  drawCircle(ring, Vec2(-3, -3), 6.0, kRed);
  drawCircle(ring, Vec2(100, 100), 5.0, kRed);
  EXPECT_GT(countNot(ring, kWhite), 0);
  EXPECT_EQ(ring.at(19, 10), kWhite);  // hollow
  EXPECT_EQ(ring.at(11, 10), kRed);    // on the ring, 8 px left of the centre

  Image huge(20, 20, kWhite);
  fillCircle(huge, Vec2(-100, -100), 1e6, kRed);
  EXPECT_EQ(countNot(huge, kWhite), 400);
  fillCircle(huge, Vec2(5, 5), std::numeric_limits<double>::infinity(), kBlack);
  EXPECT_EQ(countNot(huge, kBlack), 0);
  Image nan(20, 20, kWhite);
  fillCircle(nan, Vec2(std::numeric_limits<double>::quiet_NaN(), 3), 4.0, kRed);
  drawCircle(nan, Vec2(3, 3), std::numeric_limits<double>::quiet_NaN(), kRed);
  fillCircle(nan, Vec2(3, 3), -1.0, kRed);
  EXPECT_EQ(countNot(nan, kWhite), 0);
}

/// Whether a 4-connected flood of `background` from (x, y) reaches the image border.
bool floodReachesBorder(const Image& image, int x, int y, Rgb background) {
  std::vector<char> seen(static_cast<std::size_t>(image.width() * image.height()), 0);
  std::vector<std::pair<int, int>> stack = {{x, y}};
  while (!stack.empty()) {
    const auto [px, py] = stack.back();
    stack.pop_back();
    if (!image.inside(px, py) || !(image.at(px, py) == background)) continue;
    char& s = seen[static_cast<std::size_t>(py * image.width() + px)];
    if (s != 0) continue;
    s = 1;
    if (px == 0 || py == 0 || px == image.width() - 1 || py == image.height() - 1) return true;
    stack.insert(stack.end(), {{px + 1, py}, {px - 1, py}, {px, py + 1}, {px, py - 1}});
  }
  return false;
}

TEST(RasterCircle, RingIsHollowAndClosed) {
  for (const Vec2& centre : {Vec2(20.5, 20.5), Vec2(20.3, 19.8), Vec2(21.0, 20.0)}) {
    for (const double r : {3.0, 7.4, 15.0}) {
      Image image(41, 41, kWhite);
      drawCircle(image, centre, r, kRed, 1.0);
      const int cx = static_cast<int>(centre.x());
      const int cy = static_cast<int>(centre.y());
      EXPECT_EQ(image.at(cx, cy), kWhite);
      // The one-pixel ring has no gap a 4-connected fill could leak through.
      EXPECT_FALSE(floodReachesBorder(image, cx, cy, kWhite)) << r;
      // About 2 pi r pixels (lattice noise aside).
      const double perimeter = 2.0 * std::numbers::pi * r;
      EXPECT_NEAR(countNot(image, kWhite), perimeter, 0.2 * perimeter) << r;
    }
  }
  Image thick(41, 41, kWhite);
  drawCircle(thick, Vec2(20.3, 19.8), 12.0, kRed, 4.0);
  const double annulus = std::numbers::pi * (14.0 * 14.0 - 10.0 * 10.0);
  EXPECT_NEAR(countNot(thick, kWhite), annulus, 0.05 * annulus);
}

TEST(RasterText, DrawsAndMeasures) {
  Image image(60, 20, kWhite);
  const Vec2 origin(5, 4);
  drawText(image, origin, "J12 d3", kBlack);
  const int set = countNot(image, kWhite);
  EXPECT_GT(set, 20);
  EXPECT_EQ(textWidth("J12 d3", 1), 6 * 6);
  EXPECT_EQ(textWidth("J12 d3", 2), 72);
  EXPECT_EQ(textWidth("", 3), 0);
  // All ink lies inside the text box [5, 5 + 36) x [4, 4 + 7).
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 60; ++x) {
      if (image.at(x, y) == kBlack) {
        EXPECT_TRUE(x >= 5 && x < 5 + 36 && y >= 4 && y < 4 + 7) << x << "," << y;
      }
    }
  }
  // The space (4th glyph, columns 23..28) is blank.
  for (int y = 4; y < 11; ++y) {
    for (int x = 23; x < 29; ++x) EXPECT_EQ(image.at(x, y), kWhite);
  }
  // Scale 2 uses four times the ink.
  Image big(120, 40, kWhite);
  drawText(big, origin, "J12 d3", kBlack, 2);
  EXPECT_EQ(countNot(big, kWhite), 4 * set);
}

TEST(RasterText, LowerCaseAndUnknownCharacters) {
  Image lower(40, 10, kWhite);
  Image upper(40, 10, kWhite);
  drawText(lower, Vec2(0, 0), "abc", kBlack);
  drawText(upper, Vec2(0, 0), "ABC", kBlack);
  EXPECT_EQ(lower.pixels(), upper.pixels());
  Image unknown(10, 10, kWhite);
  drawText(unknown, Vec2(0, 0), "~", kBlack);
  EXPECT_EQ(countNot(unknown, kWhite), 16);  // a 5 x 5 box outline
  Image symbols(200, 10, kWhite);
  drawText(symbols, Vec2(0, 0), ".,:-+=/()#%;", kBlack);
  for (int g = 0; g < 12; ++g) {
    int ink = 0;
    for (int y = 0; y < 7; ++y) {
      for (int x = 6 * g; x < 6 * g + 5; ++x) ink += symbols.at(x, y) == kBlack ? 1 : 0;
    }
    EXPECT_GT(ink, 0) << g;
    EXPECT_NE(ink, 16) << g;  // not the unknown-character box
  }
}

TEST(RasterText, ClippedTextIsSafe) {
  Image image(10, 10, kWhite);
  drawText(image, Vec2(-8, -3), "MINE 42", kBlack, 1);
  drawText(image, Vec2(5, 5), "WWWW", kBlack, 1000000);
  drawText(image, Vec2(1e300, 0), "X", kBlack);
  drawText(image, Vec2(-1e300, 0), "X", kBlack);
  EXPECT_GT(countNot(image, kWhite), 0);
}

Image testPattern() {
  Image image(37, 23, Rgb{10, 20, 30});
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      image.set(x, y,
                Rgb{static_cast<std::uint8_t>(x * 7), static_cast<std::uint8_t>(y * 11),
                    static_cast<std::uint8_t>((x * y) % 256)});
    }
  }
  fillPolygon(image, {Vec2(3, 3), Vec2(30, 5), Vec2(12, 20)}, kRed);
  drawCircle(image, Vec2(18, 11), 8, kWhite, 2.0);
  drawText(image, Vec2(2, 14), "P7", kBlack);
  return image;
}

TEST(RasterPng, RoundTripsExactPixels) {
  const Image image = testPattern();
  const std::string png = encodePng(image);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.find("tIME"), std::string::npos);
  const Image back = decodePng(png);
  EXPECT_EQ(back.width(), image.width());
  EXPECT_EQ(back.height(), image.height());
  EXPECT_EQ(back.pixels(), image.pixels());
}

TEST(RasterPng, EncodingIsDeterministic) {
  const std::string first = encodePng(testPattern());
  const std::string second = encodePng(testPattern());
  EXPECT_EQ(first, second);
  Image other = testPattern();
  other.set(0, 0, Rgb{1, 2, 3});
  EXPECT_NE(encodePng(other), first);
}

TEST(RasterPng, SinglePixelAndEmptyImage) {
  Image one(1, 1, kRed);
  EXPECT_EQ(decodePng(encodePng(one)).at(0, 0), kRed);
  EXPECT_THROW(encodePng(Image(0, 0, kRed)), std::runtime_error);
}

TEST(RasterPng, GarbageThrows) {
  EXPECT_THROW(decodePng(""), std::runtime_error);
  EXPECT_THROW(decodePng("this is not a PNG file at all"), std::runtime_error);
  const std::string good = encodePng(testPattern());
  // Right signature, truncated body.
  EXPECT_THROW(decodePng(std::string_view(good).substr(0, good.size() / 2)), std::runtime_error);
  EXPECT_THROW(decodePng(std::string_view(good).substr(0, 8)), std::runtime_error);
  // A flipped byte inside the image data fails its CRC.
  std::string corrupt = good;
  const std::size_t idat = corrupt.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  corrupt[idat + 10] = static_cast<char>(corrupt[idat + 10] ^ 0x5A);
  EXPECT_THROW(decodePng(corrupt), std::runtime_error);
  // Signature followed by noise.
  std::string noise = good.substr(0, 8);
  for (int i = 0; i < 200; ++i) noise.push_back(static_cast<char>((i * 37 + 11) % 256));
  EXPECT_THROW(decodePng(noise), std::runtime_error);
}

}  // namespace
}  // namespace mineloop
