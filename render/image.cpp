#include "render/image.h"

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"

#include <stb/stb_image_write.h>
#include <stb/stb_truetype.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <mutex>
#include <ostream>

namespace rfeps::render {

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw InvalidInputError("image size must be within 1..16384 pixels a side, got " + std::to_string(w) + " x " +
                            std::to_string(h));
  rgb.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill.r;
    rgb[i + 1] = fill.g;
    rgb[i + 2] = fill.b;
  }
}

Rgb Image::at(int x, int y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void Image::set(int x, int y, Rgb c) {
  if (!inside(x, y)) return;
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
  rgb[i] = c.r;
  rgb[i + 1] = c.g;
  rgb[i + 2] = c.b;
}

void Image::blend(int x, int y, Rgb c, double a) {
  if (!inside(x, y) || !(a > 0)) return;
  a = std::min(a, 1.0);
  const Rgb o = at(x, y);
  auto mix = [a](std::uint8_t u, std::uint8_t v) {
    return static_cast<std::uint8_t>(std::lround(u * (1.0 - a) + v * a));
  };
  set(x, y, {mix(o.r, c.r), mix(o.g, c.g), mix(o.b, c.b)});
}

Rgb parse_colour(const std::string& text, const std::string& what) {
  if (text == "white") return {255, 255, 255};
  if (text == "black") return {0, 0, 0};
  if (text == "grey" || text == "gray") return {128, 128, 128};
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  if (text.size() == 7 && text[0] == '#') {
    int v[6];
    bool ok = true;
    for (int i = 0; i < 6; ++i) ok = ok && (v[i] = hex(text[static_cast<std::size_t>(i) + 1])) >= 0;
    if (ok)
      return {static_cast<std::uint8_t>(v[0] * 16 + v[1]), static_cast<std::uint8_t>(v[2] * 16 + v[3]),
              static_cast<std::uint8_t>(v[4] * 16 + v[5])};
  }
  throw InvalidInputError(what + ": expected white, black, grey or #rrggbb, got '" + text + "'");
}

Rgb colormap(double t) {
  // viridis at 9 evenly spaced stops, linearly interpolated
  static constexpr std::array<std::array<double, 3>, 9> kStops = {{{68, 1, 84},
                                                                  {71, 45, 123},
                                                                  {59, 82, 139},
                                                                  {44, 114, 142},
                                                                  {33, 145, 140},
                                                                  {40, 174, 128},
                                                                  {94, 201, 98},
                                                                  {173, 220, 48},
                                                                  {253, 231, 37}}};
  if (!(t > 0)) t = 0;  // NaN -> 0
  if (t > 1) t = 1;
  const double s = t * 8.0;
  const int i = std::min(7, static_cast<int>(s));
  const double f = s - i;
  Rgb c;
  std::uint8_t* out[3] = {&c.r, &c.g, &c.b};
  for (int k = 0; k < 3; ++k)
    *out[k] = static_cast<std::uint8_t>(std::lround(kStops[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] * (1 - f) +
                                                    kStops[static_cast<std::size_t>(i) + 1][static_cast<std::size_t>(k)] * f));
  return c;
}

std::vector<std::uint8_t> encode_png(const Image& image) {
  std::vector<std::uint8_t> out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<std::uint8_t>*>(ctx);
    const auto* p = static_cast<const std::uint8_t*>(data);
    v->insert(v->end(), p, p + size);
  };
  if (image.width < 1 || image.height < 1) throw InvalidInputError("encode_png: empty image");
  if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw IoError("encode_png: stb_image_write failed");
  return out;
}

void write_png(const std::string& path, const Image& image) {
  const std::vector<std::uint8_t> bytes = encode_png(image);
  write_file_atomic(
      path, [&](std::ostream& os) { os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size())); },
      true);
}

const std::string& font_path() {
  static const std::string path = [] {
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("RFEPS_FONT")) candidates.emplace_back(env);
    candidates.emplace_back("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf");
    for (const std::string& c : candidates)
      if (std::ifstream(c, std::ios::binary).good()) return c;
    log_warning("rfeps render: no font (fonts-dejavu-core or $RFEPS_FONT); images are drawn without labels");
    return std::string();
  }();
  return path;
}

namespace {

struct Font {
  std::vector<unsigned char> data;
  stbtt_fontinfo info{};
  bool ok = false;
};

const Font& font() {
  static const Font f = [] {
    Font r;
    const std::string& p = font_path();
    if (p.empty()) return r;
    std::ifstream in(p, std::ios::binary);
    r.data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    r.ok = !r.data.empty() && stbtt_InitFont(&r.info, r.data.data(), stbtt_GetFontOffsetForIndex(r.data.data(), 0)) != 0;
    if (!r.ok) log_warning("rfeps render: cannot read the font ", p, "; images are drawn without labels");
    return r;
  }();
  return f;
}

// Lays out `text`; calls glyph(codepoint, x0 in pixels, scale) for each character; returns the width.
template <class F>
int layout(const std::string& text, int px, F&& glyph) {
  const Font& f = font();
  if (!f.ok || text.empty()) return 0;
  const float scale = stbtt_ScaleForPixelHeight(&f.info, static_cast<float>(px));
  float x = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const int cp = static_cast<unsigned char>(text[i]);
    int advance = 0, lsb = 0;
    stbtt_GetCodepointHMetrics(&f.info, cp, &advance, &lsb);
    glyph(cp, x, scale);
    x += static_cast<float>(advance) * scale;
    if (i + 1 < text.size())
      x += scale * static_cast<float>(stbtt_GetCodepointKernAdvance(&f.info, cp, static_cast<unsigned char>(text[i + 1])));
  }
  return static_cast<int>(std::ceil(x));
}

}  // namespace

int text_width(const std::string& text, int px) {
  return layout(text, px, [](int, float, float) {});
}

int draw_text(Image& image, int x, int y, const std::string& text, int px, Rgb colour) {
  const Font& f = font();
  if (!f.ok) return 0;
  int ascent = 0, descent = 0, gap = 0;
  stbtt_GetFontVMetrics(&f.info, &ascent, &descent, &gap);
  return layout(text, px, [&](int cp, float x0, float scale) {
    const int baseline = y + static_cast<int>(std::lround(ascent * scale));
    int x1 = 0, y1 = 0, x2 = 0, y2 = 0;
    stbtt_GetCodepointBitmapBox(&f.info, cp, scale, scale, &x1, &y1, &x2, &y2);
    const int w = x2 - x1, h = y2 - y1;
    if (w <= 0 || h <= 0) return;
    std::vector<unsigned char> bmp(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    stbtt_MakeCodepointBitmap(&f.info, bmp.data(), w, h, w, scale, scale, cp);
    const int gx = x + static_cast<int>(std::lround(x0)) + x1, gy = baseline + y1;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i)
        image.blend(gx + i, gy + j, colour, bmp[static_cast<std::size_t>(j) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i)] / 255.0);
  });
}

Image sheet(const std::vector<Image>& tiles, int columns, Rgb fill) {
  if (tiles.empty() || columns < 1) throw InvalidInputError("sheet: no tiles");
  const int w = tiles[0].width, h = tiles[0].height;
  for (const Image& t : tiles)
    if (t.width != w || t.height != h) throw InvalidInputError("sheet: the tiles differ in size");
  const int n = static_cast<int>(tiles.size()), cols = std::min(columns, n), rows = (n + cols - 1) / cols;
  Image out(w * cols, h * rows, fill);
  for (int k = 0; k < n; ++k) {
    const int ox = (k % cols) * w, oy = (k / cols) * h;
    for (int y = 0; y < h; ++y)
      std::copy_n(tiles[static_cast<std::size_t>(k)].rgb.begin() + static_cast<std::ptrdiff_t>(y) * w * 3, static_cast<std::size_t>(w) * 3,
                  out.rgb.begin() + (static_cast<std::ptrdiff_t>(oy + y) * out.width + ox) * 3);
  }
  return out;
}

}  // namespace rfeps::render
