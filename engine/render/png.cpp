// Image tiling and PNG output for the renderer (engine/render/render.hpp). Invariant: the PNG bytes are a
// function of the pixels alone (stb_image_write's fixed zlib settings, no timestamps).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "engine/core/error.hpp"
#include "engine/render/render.hpp"

namespace mm {

Image tile_images(const std::vector<Image>& tiles, int32_t cols) {
  if (tiles.empty()) throw InputError("render: nothing to tile");
  if (cols <= 0) throw InputError("render: grid columns " + std::to_string(cols) + " is not positive");
  const int32_t w = tiles[0].width, h = tiles[0].height;
  for (size_t i = 1; i < tiles.size(); ++i)
    if (tiles[i].width != w || tiles[i].height != h)
      throw InputError("render: tile " + std::to_string(i) + " is " + std::to_string(tiles[i].width) + "x" +
                       std::to_string(tiles[i].height) + ", tile 0 is " + std::to_string(w) + "x" +
                       std::to_string(h));
  cols = std::min<int32_t>(cols, static_cast<int32_t>(tiles.size()));
  const int32_t rows = static_cast<int32_t>((tiles.size() + cols - 1) / cols);
  Image out;
  out.width = cols * w;
  out.height = rows * h;
  out.rgb.assign(3 * static_cast<size_t>(out.width) * out.height, kBackgroundGrey);
  for (size_t i = 0; i < tiles.size(); ++i) {
    const size_t x0 = (i % cols) * w, y0 = (i / cols) * h;
    for (int32_t y = 0; y < h; ++y)
      std::copy_n(tiles[i].rgb.data() + 3 * static_cast<size_t>(y) * w, 3 * static_cast<size_t>(w),
                  out.rgb.data() + 3 * ((y0 + y) * out.width + x0));
  }
  return out;
}

void write_png(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * static_cast<size_t>(image.width) * image.height)
    throw Error("write_png: " + path + ": image buffer does not match its size " + std::to_string(image.width) +
                "x" + std::to_string(image.height));
  const std::string tmp = path + ".tmp";
  if (!stbi_write_png(tmp.c_str(), image.width, image.height, 3, image.rgb.data(), 3 * image.width)) {
    std::remove(tmp.c_str());
    throw Error("write_png: cannot write " + path);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error("write_png: cannot write " + path + ": " + ec.message());
  }
}

}  // namespace mm
