// render_image: an icosphere is drawn where the camera frames it (lit centre, background corners), the
// serial and TBB paths give the same bytes for every view and shading mode, wireframe and back faces
// change the pixels, tiling places tiles, and write_png writes a PNG.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/render/render.hpp"

using namespace mm;

namespace {

const uint8_t* pixel(const Image& img, int32_t x, int32_t y) { return img.rgb.data() + 3 * (size_t(y) * img.width + x); }

bool is_background(const Image& img, int32_t x, int32_t y) {
  const uint8_t* p = pixel(img, x, y);
  return p[0] == kBackgroundGrey && p[1] == kBackgroundGrey && p[2] == kBackgroundGrey;
}

RenderOptions small(View view) {
  RenderOptions o;
  o.width = 96;
  o.height = 64;
  o.view = view;
  return o;
}

}  // namespace

TEST(RenderImage, SphereCentreLitCornersBackground) {
  const TriMesh sphere = make_icosphere(3);
  for (View view : {View::front, View::side, View::top, View::iso})
    for (bool perspective : {false, true}) {
      RenderOptions o = small(view);
      o.perspective = perspective;
      const Image img = render_image(sphere, mesh_box(sphere), o, Exec{});
      ASSERT_EQ(img.rgb.size(), size_t(3 * 96 * 64));
      EXPECT_FALSE(is_background(img, 48, 32)) << "view " << int(view) << " perspective " << perspective;
      const uint8_t* c = pixel(img, 48, 32);
      EXPECT_GT(c[0] + c[1] + c[2], 3 * 60) << "centre is dark";
      EXPECT_GT(c[2], c[0]) << "centre shows the (bluish) outside, not the (red) inside";
      for (auto [x, y] : {std::pair{0, 0}, {95, 0}, {0, 63}, {95, 63}}) EXPECT_TRUE(is_background(img, x, y));
    }
}

TEST(RenderImage, SphereFillsTheFrameHeight) {
  const TriMesh sphere = make_icosphere(3);
  const Image img = render_image(sphere, mesh_box(sphere), small(View::front), Exec{});
  int32_t top = -1, bottom = -1;
  for (int32_t y = 0; y < img.height; ++y)
    if (!is_background(img, 48, y)) {
      if (top < 0) top = y;
      bottom = y;
    }
  // The orthographic frame adds a 5% margin: the sphere spans about 64 / 1.05 = 61 rows.
  EXPECT_GE(bottom - top + 1, 56);
  EXPECT_LE(bottom - top + 1, 62);
}

TEST(RenderImage, SerialEqualsParallel) {
  const TriMesh sphere = make_icosphere(4);
  for (View view : {View::front, View::iso})
    for (bool smooth : {false, true})
      for (bool wire : {false, true}) {
        RenderOptions o = small(view);
        o.width = 200;
        o.height = 150;
        o.smooth = smooth;
        o.wireframe = wire;
        o.perspective = wire;
        const Image s = render_image(sphere, mesh_box(sphere), o, Exec{true, 0});
        const Image p = render_image(sphere, mesh_box(sphere), o, Exec{false, 0});
        const Image p2 = render_image(sphere, mesh_box(sphere), o, Exec{false, 0});
        EXPECT_EQ(s.rgb, p.rgb);
        EXPECT_EQ(p.rgb, p2.rgb);
      }
}

TEST(RenderImage, WireframeAndFlatChangePixels) {
  const TriMesh sphere = make_icosphere(2);
  RenderOptions o = small(View::iso);
  const Image plain = render_image(sphere, mesh_box(sphere), o, Exec{});
  o.wireframe = true;
  const Image wire = render_image(sphere, mesh_box(sphere), o, Exec{});
  o.wireframe = false;
  o.smooth = false;
  const Image flat = render_image(sphere, mesh_box(sphere), o, Exec{});
  EXPECT_NE(plain.rgb, wire.rgb);
  EXPECT_NE(plain.rgb, flat.rgb);
  // The wireframe only darkens pixels on the mesh, never the background.
  for (int32_t y = 0; y < o.height; ++y)
    for (int32_t x = 0; x < o.width; ++x)
      if (is_background(plain, x, y)) {
        EXPECT_TRUE(is_background(wire, x, y));
      }
}

TEST(RenderImage, InsideOutMeshShowsBackFaces) {
  TriMesh sphere = make_icosphere(3);
  const Image out = render_image(sphere, mesh_box(sphere), small(View::front), Exec{});
  for (Tri& t : sphere.F) std::swap(t[1], t[2]);
  const Image in = render_image(sphere, mesh_box(sphere), small(View::front), Exec{});
  const uint8_t* a = pixel(out, 48, 32);
  const uint8_t* b = pixel(in, 48, 32);
  EXPECT_GT(a[2], a[0]);
  EXPECT_GT(b[0], b[2]) << "an inside-out sphere is drawn in the back-face colour";
}

TEST(RenderImage, SameFrameShowsRelativeSize) {
  const TriMesh big = make_icosphere(2);
  TriMesh tiny = big;
  for (Vec3& v : tiny.V) v *= 0.25;
  const Box frame = box_union(mesh_box(big), mesh_box(tiny));
  auto covered = [](const Image& img) {
    int64_t n = 0;
    for (int32_t y = 0; y < img.height; ++y)
      for (int32_t x = 0; x < img.width; ++x) n += !is_background(img, x, y);
    return n;
  };
  const int64_t own = covered(render_image(tiny, mesh_box(tiny), small(View::front), Exec{}));
  const int64_t shared = covered(render_image(tiny, frame, small(View::front), Exec{}));
  EXPECT_LT(shared * 8, own) << "in the big sphere's frame the small sphere covers ~1/16 of the pixels";
}

TEST(RenderImage, TilesAndErrors) {
  const TriMesh sphere = make_icosphere(1);
  const Image a = render_image(sphere, mesh_box(sphere), small(View::front), Exec{});
  const Image b = render_image(sphere, mesh_box(sphere), small(View::top), Exec{});
  const Image t = tile_images({a, b, a}, 2);
  ASSERT_EQ(t.width, 2 * 96);
  ASSERT_EQ(t.height, 2 * 64);
  for (int32_t y = 0; y < 64; ++y)
    for (int32_t x = 0; x < 96; ++x) {
      ASSERT_TRUE(std::equal(pixel(a, x, y), pixel(a, x, y) + 3, pixel(t, x, y)));
      ASSERT_TRUE(std::equal(pixel(b, x, y), pixel(b, x, y) + 3, pixel(t, 96 + x, y)));
      ASSERT_TRUE(std::equal(pixel(a, x, y), pixel(a, x, y) + 3, pixel(t, x, 64 + y)));
      ASSERT_TRUE(is_background(t, 96 + x, 64 + y));
    }

  TriMesh bad = sphere;
  bad.F[3][1] = 1000;
  EXPECT_THROW(render_image(bad, mesh_box(sphere), small(View::iso), Exec{}), InputError);
  bad = sphere;
  bad.V[2][0] = std::nan("");
  EXPECT_THROW(render_image(bad, mesh_box(sphere), small(View::iso), Exec{}), InputError);
  EXPECT_THROW(mesh_box(TriMesh{}), InputError);
  RenderOptions zero = small(View::iso);
  zero.width = 0;
  EXPECT_THROW(render_image(sphere, mesh_box(sphere), zero, Exec{}), OptionError);
  RenderOptions other = small(View::iso);
  other.width = 50;
  EXPECT_THROW(tile_images({a, render_image(sphere, mesh_box(sphere), other, Exec{})}, 2), InputError);
}

TEST(RenderImage, WritesPngDeterministically) {
  const TriMesh sphere = make_icosphere(3);
  const Image img = render_image(sphere, mesh_box(sphere), small(View::iso), Exec{});
  const auto dir = std::filesystem::temp_directory_path();
  const std::string p1 = (dir / "mm_render_test_1.png").string(), p2 = (dir / "mm_render_test_2.png").string();
  write_png(p1, img);
  write_png(p2, render_image(sphere, mesh_box(sphere), small(View::iso), Exec{true, 0}));
  auto slurp = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string a = slurp(p1), b = slurp(p2);
  ASSERT_GE(a.size(), 8u);
  EXPECT_EQ(a.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(a, b);
  EXPECT_FALSE(std::filesystem::exists(p1 + ".tmp"));
  std::remove(p1.c_str());
  std::remove(p2.c_str());
  EXPECT_THROW(write_png((dir / "no_such_dir_mm" / "x.png").string(), img), Error);
}
