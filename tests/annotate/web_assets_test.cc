#include "annotate/web_assets.h"

#include <regex>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace org::annotate {
namespace {

TEST(WebAssetsTest, PagesAndScriptsAreEmbedded) {
  for (const char* name : {"labels.html", "labels.js", "pairs.html", "pairs.js", "common.js", "style.css"}) {
    const auto asset = FindWebAsset(name);
    ASSERT_TRUE(asset) << name;
    EXPECT_GT(asset->data.size(), 100u) << name;
  }
  EXPECT_EQ(FindWebAsset("labels.html")->mime_type, "text/html; charset=utf-8");
  EXPECT_EQ(FindWebAsset("labels.js")->mime_type, "text/javascript; charset=utf-8");
  EXPECT_FALSE(FindWebAsset("../labels.html"));
  EXPECT_FALSE(FindWebAsset(""));
}

TEST(WebAssetsTest, EveryReferencedFileExists) {
  const std::regex ref(R"re((?:src|href)="/web/([^"]+)")re");
  for (const WebAsset& page : WebAssets()) {
    if (page.mime_type.substr(0, 9) != "text/html") continue;
    const std::string text(page.data);
    int refs = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), ref); it != std::sregex_iterator(); ++it) {
      EXPECT_TRUE(FindWebAsset((*it)[1].str())) << page.name << " refers to " << (*it)[1].str();
      ++refs;
    }
    EXPECT_GE(refs, 3) << page.name;
  }
}

}  // namespace
}  // namespace org::annotate
