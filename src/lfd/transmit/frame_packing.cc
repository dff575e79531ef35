#include "lfd/transmit/frame_packing.h"

#include <algorithm>
#include <cstdlib>

#include "lfd/util/error.h"
#include "lfd/util/path_names.h"

namespace lfd {

PackLayout MakePackLayout(const UsageMasks& masks, PackMode mode) {
  PackLayout layout;
  layout.mode = mode;
  const std::vector<cv::Rect> boxes = masks.BoundingBoxes();
  // Transposed, a box is box.height wide and box.width tall. Columns as wide as the widest
  // band; as many columns as needed to keep each under kMaxPackedHeight rows, balanced.
  // Regions start on even rows and columns, so that no 2×2 block of the coder's 4:2:0 chroma
  // straddles two regions (their colours would bleed into each other's edge pixels).
  auto even = [](int n) { return n + (n & 1); };
  int total = 0, band_width = 0, tallest = 0;
  for (size_t i = 0; i < masks.masks.size(); ++i) {
    layout.cameras.push_back(masks.masks[i].size());
    total += even(boxes[i].width);
    band_width = std::max(band_width, even(boxes[i].height));
    tallest = std::max(tallest, even(boxes[i].width));
  }
  // The columns greedy filling needs at a given height.
  auto columns_at = [&](int height) {
    int used = 1, y = 0;
    for (const cv::Rect& b : boxes) {
      if (b.area() == 0) continue;
      if (y + even(b.width) > height) {
        ++used;
        y = 0;
      }
      y += even(b.width);
    }
    return used;
  };
  // The fewest columns of at most kMaxPackedHeight rows, then the lowest height at which
  // greedy filling keeps to them (an average height alone would spill a last box into an
  // extra column).
  int columns = std::max(1, (total + kMaxPackedHeight - 1) / kMaxPackedHeight);
  int column_height = std::max(tallest, even((total + columns - 1) / columns));
  while (columns_at(column_height) > columns) {
    column_height += 2;
    if (column_height > std::max(kMaxPackedHeight, tallest)) {
      ++columns;
      column_height = std::max(tallest, even((total + columns - 1) / columns));
    }
  }
  int x = 0, y = 0;
  for (size_t i = 0; i < masks.masks.size(); ++i) {
    if (boxes[i].area() == 0) continue;
    if (y + even(boxes[i].width) > column_height) {
      x += band_width;
      y = 0;
    }
    PackLayout::Region r;
    r.camera = static_cast<int>(i);
    r.box = boxes[i];
    r.packed_x = x;
    r.packed_y = y;
    y += even(r.box.width);
    layout.height = std::max(layout.height, y);
    layout.width = std::max(layout.width, x + r.box.height);
    layout.regions.push_back(r);
  }
  // H.264 wants even sizes.
  layout.width += layout.width % 2;
  layout.height += layout.height % 2;
  return layout;
}

namespace {

// Mask mode sends only the used pixels, but what stands in the others decides what the coder
// does at their edges: zeros make a hard edge at every strip border, whose ringing and 4:2:0
// chroma (a 2×2 block averaging a used pixel with black) cost bits and quality exactly where
// the display reads. Instead every unused pixel repeats the nearest used pixel of its row
// (rows without any repeat the nearest row that has one): flat runs, cheap to code, no edges.
void FillUnusedFromUsed(const cv::Mat& used, cv::Mat* crop) {
  const int w = crop->cols, h = crop->rows;
  std::vector<int> filled_rows;
  for (int y = 0; y < h; ++y) {
    const uint8_t* m = used.ptr<uint8_t>(y);
    cv::Vec3b* row = crop->ptr<cv::Vec3b>(y);
    int last = -1;  // the last used pixel to the left
    for (int x = 0; x < w; ++x) {
      if (m[x]) {
        // The gap before it: its left half from the previous used pixel, the rest from this one.
        const int from = last < 0 ? 0 : (last + x + 1) / 2;
        for (int g = last + 1; g < x; ++g) row[g] = g < from ? row[last] : row[x];
        last = x;
      }
    }
    if (last < 0) continue;
    for (int g = last + 1; g < w; ++g) row[g] = row[last];
    filled_rows.push_back(y);
  }
  if (filled_rows.empty()) return;
  size_t k = 0;
  for (int y = 0; y < h; ++y) {
    while (k + 1 < filled_rows.size() && std::abs(filled_rows[k + 1] - y) <= std::abs(filled_rows[k] - y)) ++k;
    if (filled_rows[k] != y && !cv::countNonZero(used.row(y))) crop->row(filled_rows[k]).copyTo(crop->row(y));
  }
}

}  // namespace

cv::Mat PackFrame(const PackLayout& layout, const UsageMasks& masks, const std::vector<cv::Mat>& cameras) {
  LFD_REQUIRE(cameras.size() == layout.cameras.size(), "pack: {} camera images for a layout of {} cameras",
              cameras.size(), layout.cameras.size());
  for (size_t i = 0; i < cameras.size(); ++i) {
    LFD_REQUIRE(cameras[i].type() == CV_8UC3 && cameras[i].size() == layout.cameras[i],
                "pack: camera {} image is {}×{}, expected {}×{}", i, cameras[i].cols, cameras[i].rows,
                layout.cameras[i].width, layout.cameras[i].height);
  }
  cv::Mat packed(layout.height, layout.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (const PackLayout::Region& r : layout.regions) {
    cv::Mat crop = cameras[static_cast<size_t>(r.camera)](r.box).clone();
    if (layout.mode == PackMode::kMask) FillUnusedFromUsed(masks.masks[static_cast<size_t>(r.camera)](r.box), &crop);
    cv::Mat transposed;
    cv::transpose(crop, transposed);
    transposed.copyTo(packed(r.packed_rect()));
  }
  return packed;
}

std::vector<cv::Mat> UnpackFrame(const PackLayout& layout, const cv::Mat& packed) {
  LFD_REQUIRE(packed.type() == CV_8UC3 && packed.cols == layout.width && packed.rows == layout.height,
              "unpack: packed frame is {}×{}, the layout expects {}×{}", packed.cols, packed.rows, layout.width,
              layout.height);
  std::vector<cv::Mat> cameras;
  for (const cv::Size& s : layout.cameras) cameras.emplace_back(s, CV_8UC3, cv::Scalar(0, 0, 0));
  for (const PackLayout::Region& r : layout.regions) {
    cv::Mat back;
    cv::transpose(packed(r.packed_rect()), back);
    back.copyTo(cameras[static_cast<size_t>(r.camera)](r.box));
  }
  return cameras;
}

nlohmann::json PackLayout::ToJson() const {
  nlohmann::json regions_json = nlohmann::json::array();
  for (const Region& r : regions) {
    regions_json.push_back({{"camera", r.camera}, {"box", {r.box.x, r.box.y, r.box.width, r.box.height}}, {"packed_x", r.packed_x}, {"packed_y", r.packed_y}});
  }
  nlohmann::json sizes = nlohmann::json::array();
  for (const cv::Size& s : cameras) sizes.push_back({s.width, s.height});
  nlohmann::json j = {{"format", "lfd-packed-frame"}, {"version", 1}, {"mode", mode == PackMode::kMask ? "mask" : "bbox"},
                      {"width", width}, {"height", height}, {"cameras", sizes}, {"regions", regions_json}};
  if (!camera_names.empty()) j["camera_names"] = camera_names;
  return j;
}

namespace {

// Sizes a layout may name: bounded, so that a broken file cannot make unpacking allocate
// without limit.
constexpr int kMaxImageSide = 16384;

int SizeField(const JsonValue& v) {
  const int n = v.AsPositiveInt();
  if (n > kMaxImageSide) v.Fail(fmt::format("a size of 1…{} pixels", kMaxImageSide));
  return n;
}

}  // namespace

PackLayout PackLayout::FromJson(const JsonValue& j) {
  j.ExpectOnlyKeys({"format", "version", "mode", "width", "height", "cameras", "regions", "camera_names"});
  if (!j.Has("format") || j.Get("format").AsString() != "lfd-packed-frame") {
    j.FailMessage("not an lfd packed-frame layout (expected \"format\": \"lfd-packed-frame\")");
  }
  if (j.Get("version").AsInt() != 1) j.Get("version").Fail("version 1");
  PackLayout l;
  const JsonValue mode = j.Get("mode");
  const std::string m = mode.AsString();
  if (m != "mask" && m != "bbox") mode.Fail("\"mask\" or \"bbox\"");
  l.mode = m == "mask" ? PackMode::kMask : PackMode::kBoundingBox;
  l.width = SizeField(j.Get("width"));
  l.height = SizeField(j.Get("height"));
  const JsonValue cameras = j.Get("cameras");
  if (cameras.Size() == 0 || cameras.Size() > 4096) cameras.Fail("a list of 1…4096 camera sizes [width, height]");
  for (const JsonValue& c : cameras.Elements()) {
    if (c.Size() != 2) c.Fail("[width, height]");
    l.cameras.emplace_back(SizeField(c.At(0)), SizeField(c.At(1)));
  }
  // Every region must lie inside its camera and the packed image (transposed there).
  const JsonValue regions = j.Get("regions");
  regions.Size();
  std::vector<int> region_of(l.cameras.size(), -1);  // one region a camera: a part names its region by camera
  for (const JsonValue& r : regions.Elements()) {
    r.ExpectOnlyKeys({"camera", "box", "packed_x", "packed_y"});
    Region region;
    region.camera = r.Get("camera").AsInt();
    if (region.camera < 0 || region.camera >= static_cast<int>(l.cameras.size())) {
      r.Get("camera").Fail(fmt::format("a camera index within 0…{}", l.cameras.size() - 1));
    }
    int& first = region_of[static_cast<size_t>(region.camera)];
    if (first >= 0) r.Get("camera").FailMessage(fmt::format("camera {} already has a region (regions[{}])", region.camera, first));
    first = static_cast<int>(l.regions.size());
    const JsonValue b = r.Get("box");
    if (b.Size() != 4) b.Fail("[x, y, width, height]");
    region.box = cv::Rect(b.At(0).AsInt(), b.At(1).AsInt(), b.At(2).AsInt(), b.At(3).AsInt());
    region.packed_x = r.Get("packed_x").AsInt();
    region.packed_y = r.Get("packed_y").AsInt();
    const cv::Size s = l.cameras[static_cast<size_t>(region.camera)];
    const cv::Rect& x = region.box;
    // In 64 bits: the sums of two ints read from a file may overflow an int.
    const auto sum = [](int a, int b) { return static_cast<int64_t>(a) + b; };
    if (x.x < 0 || x.y < 0 || x.width <= 0 || x.height <= 0 || sum(x.x, x.width) > s.width ||
        sum(x.y, x.height) > s.height || region.packed_x < 0 || region.packed_y < 0 ||
        sum(region.packed_y, x.width) > l.height || sum(region.packed_x, x.height) > l.width) {
      r.FailMessage(fmt::format("region of camera {} does not fit its camera ({}×{}) or the packed frame ({}×{})",
                                region.camera, s.width, s.height, l.width, l.height));
    }
    l.regions.push_back(region);
  }
  if (j.Has("camera_names")) {
    const JsonValue names = j.Get("camera_names");
    if (names.Size() != l.cameras.size()) names.Fail(fmt::format("{} names, one per camera", l.cameras.size()));
    for (const JsonValue& n : names.Elements()) l.camera_names.push_back(n.AsString());
    RequireUniqueSafePathNames(l.camera_names, j.source() + ": camera_names");
  }
  return l;
}

}  // namespace lfd
