#pragma once
/// \file image.h
/// RGB images of rfeps render: pixels, PNG encoding (Debian's libstb, stb_image_write), text
/// (stb_truetype with the DejaVu Sans font of Debian's fonts-dejavu-core), the colour map of the
/// error maps, and sheets of several images. Same input -> same bytes.

#include <cstdint>
#include <string>
#include <vector>

namespace rfeps::render {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

/// A width x height RGB image, rows top to bottom, 3 bytes per pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  Image() = default;
  /// Throws InvalidInputError unless 1 <= width, height <= 16384.
  Image(int width, int height, Rgb fill);
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  Rgb at(int x, int y) const;
  void set(int x, int y, Rgb c);
  /// c blended over the pixel with opacity a in [0, 1].
  void blend(int x, int y, Rgb c, double a);
};

/// "white", "black", "grey" or "#rrggbb". Throws InvalidInputError naming `what` otherwise.
Rgb parse_colour(const std::string& text, const std::string& what = "colour");

/// The colour map of error maps: viridis (dark blue at 0, yellow at 1), t clamped to [0, 1].
Rgb colormap(double t);

/// PNG bytes of `image` (8-bit RGB, stb's default compression).
std::vector<std::uint8_t> encode_png(const Image& image);

/// Writes `image` as PNG to `path` atomically. Throws IoError naming the file.
void write_png(const std::string& path, const Image& image);

/// The font file of the labels: $RFEPS_FONT, else DejaVu Sans from fonts-dejavu-core; empty when
/// neither exists (then draw_text draws nothing and returns 0).
const std::string& font_path();

/// Draws `text` (ASCII) with its top-left corner at (x, y), `px` pixels high, in `colour`
/// (anti-aliased). Returns the width drawn in pixels (0 without a font).
int draw_text(Image& image, int x, int y, const std::string& text, int px, Rgb colour);

/// Width in pixels that draw_text would use (0 without a font).
int text_width(const std::string& text, int px);

/// Tiles (all of one size) in rows of `columns`, left to right, top to bottom; empty cells take
/// `fill`. Throws InvalidInputError when the tiles differ in size or there are none.
Image sheet(const std::vector<Image>& tiles, int columns, Rgb fill);

}  // namespace rfeps::render
