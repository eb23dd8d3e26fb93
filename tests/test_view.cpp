// `ricci view`: a self-contained page that headless Chromium draws, both panes (the surface with
// its checkerboard and the domain), checked on a screenshot; a UV file of another mesh is
// refused naming the face.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_paths.hpp"

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>

namespace ricci {
namespace {

namespace fs = std::filesystem;

int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::string q(const std::string& p) {
  std::string s(1, '\'');
  s.append(p);
  s.push_back('\'');
  return s;
}
std::string q(const fs::path& p) { return q(p.string()); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Files {
  fs::path dir = fs::temp_directory_path() / ("ricci_view_" + std::to_string(::getpid()));
  Files() { fs::create_directories(dir); }
  ~Files() { fs::remove_all(dir); }
};

TEST(View, ChromiumDrawsTheSurfaceAndTheDomain) {
  Files t;
  const fs::path mesh = test::data_dir() / "cat_head.obj", uv = t.dir / "uv.obj", html = t.dir / "view.html",
                 png = t.dir / "shot.png";
  const std::string cli = q(test::cli_path());
  ASSERT_EQ(sh(cli + " map " + q(mesh) + " -o " + q(uv) + " --quiet"), 0);
  const fs::path err = t.dir / "err.txt";
  const int code = sh(cli + " view " + q(mesh) + " " + q(uv) + " -o " + q(html) + " 2>" + q(err));
  if (code == 2 && slurp(err).find("no three.js") != std::string::npos)
    GTEST_SKIP() << "this build has no three.js: scripts/install-deps.sh";
  ASSERT_EQ(code, 0);
  const std::string page = slurp(html);
  EXPECT_EQ(page.find("<script src"), std::string::npos);  // self-contained
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_NE(page.find("THREE"), std::string::npos);
  {  // a file name is text in the page, not markup
    const fs::path odd = t.dir / "<b>cat.obj";
    fs::copy_file(mesh, odd);
    ASSERT_EQ(sh(cli + " view " + q(odd) + " " + q(uv) + " -o " + q(t.dir / "odd.html")), 0);
    const std::string p2 = slurp(t.dir / "odd.html");
    EXPECT_NE(p2.find("&lt;b&gt;cat.obj"), std::string::npos);
    EXPECT_EQ(p2.find("<b>cat.obj"), std::string::npos);
  }
  if (sh("command -v chromium >/dev/null 2>&1") != 0) GTEST_SKIP() << "chromium not installed: scripts/install-deps.sh";
  ASSERT_EQ(sh("timeout 120 chromium --headless=new --no-sandbox --disable-gpu --enable-unsafe-swiftshader "
               "--use-angle=swiftshader --user-data-dir=" + q(t.dir / "profile") +
               " --window-size=1200,600 --screenshot=" + q(png) + " " + q(std::string("file://").append(html.string())) +
               " >/dev/null 2>&1"),
            0);
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(png.c_str(), &w, &h, &n, 3);
  ASSERT_NE(data, nullptr);
  ASSERT_GE(w, 600);
  // Dark checks (#283c96) and light checks in each half: both panes drew their mesh.
  long dark[2] = {0, 0}, light[2] = {0, 0};
  for (int y = 40; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = data + 3 * (static_cast<long>(y) * w + x);
      const int half = x < w / 2 ? 0 : 1;
      if (p[2] > 120 && p[0] < 90 && p[1] < 110) ++dark[half];
      if (p[0] > 215 && p[0] < 250 && p[2] < 235 && p[2] > 200) ++light[half];
    }
  stbi_image_free(data);
  for (int half : {0, 1}) {
    EXPECT_GT(dark[half], 5000) << "pane " << half;
    EXPECT_GT(light[half], 5000) << "pane " << half;
  }
}

TEST(View, RefusesTheUvOfAnotherMesh) {
  Files t;
  const std::string cli = q(test::cli_path());
  const fs::path uv = t.dir / "torus_uv.obj";
  ASSERT_EQ(sh(cli + " map " + q(test::data_dir() / "torus.obj") + " -o " + q(uv) + " --quiet"), 0);
  const fs::path err = t.dir / "err.txt", html = t.dir / "v.html";
  const int code = sh(cli + " view " + q(test::data_dir() / "cat_head.obj") + " " + q(uv) + " -o " + q(html) +
                      " 2>" + q(err));
  EXPECT_EQ(code, 2);
  EXPECT_FALSE(fs::exists(html));
  const std::string e = slurp(err);
  EXPECT_NE(e.find("face 0"), std::string::npos) << e;
}

}  // namespace
}  // namespace ricci
