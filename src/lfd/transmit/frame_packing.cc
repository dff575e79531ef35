#include "lfd/transmit/frame_packing.h"

#include <algorithm>

#include "lfd/util/error.h"

namespace lfd {

PackLayout MakePackLayout(const UsageMasks& masks, PackMode mode) {
  PackLayout layout;
  layout.mode = mode;
  const std::vector<cv::Rect> boxes = masks.BoundingBoxes();
  // Transposed, a box is box.height wide and box.width tall. Columns as wide as the widest
  // band; as many columns as needed to keep each under kMaxPackedHeight rows, balanced.
  int total = 0, band_width = 0, tallest = 0;
  for (size_t i = 0; i < masks.masks.size(); ++i) {
    layout.cameras.push_back(masks.masks[i].size());
    total += boxes[i].width;
    band_width = std::max(band_width, boxes[i].height);
    tallest = std::max(tallest, boxes[i].width);
  }
  const int columns = std::max(1, (total + kMaxPackedHeight - 1) / kMaxPackedHeight);
  const int column_height = std::max(tallest, (total + columns - 1) / columns);
  int x = 0, y = 0;
  for (size_t i = 0; i < masks.masks.size(); ++i) {
    if (boxes[i].area() == 0) continue;
    if (y + boxes[i].width > column_height) {
      x += band_width;
      y = 0;
    }
    PackLayout::Region r;
    r.camera = static_cast<int>(i);
    r.box = boxes[i];
    r.packed_x = x;
    r.packed_y = y;
    y += r.box.width;
    layout.height = std::max(layout.height, y);
    layout.width = std::max(layout.width, x + r.box.height);
    layout.regions.push_back(r);
  }
  // H.264 wants even sizes.
  layout.width += layout.width % 2;
  layout.height += layout.height % 2;
  return layout;
}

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
    if (layout.mode == PackMode::kMask) {
      cv::Mat cleared(crop.size(), CV_8UC3, cv::Scalar(0, 0, 0));
      crop.copyTo(cleared, masks.masks[static_cast<size_t>(r.camera)](r.box));
      crop = cleared;
    }
    cv::Mat transposed;
    cv::transpose(crop, transposed);
    transposed.copyTo(packed(cv::Rect(r.packed_x, r.packed_y, transposed.cols, transposed.rows)));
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
    cv::transpose(packed(cv::Rect(r.packed_x, r.packed_y, r.box.height, r.box.width)), back);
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
  return {{"format", "lfd-packed-frame"}, {"version", 1}, {"mode", mode == PackMode::kMask ? "mask" : "bounding_box"},
          {"width", width}, {"height", height}, {"cameras", sizes}, {"regions", regions_json}};
}

PackLayout PackLayout::FromJson(const nlohmann::json& j, const std::string& source) {
  PackLayout l;
  try {
    if (j.at("format") != "lfd-packed-frame" || j.at("version") != 1) {
      ThrowInputError("{}: not an lfd packed-frame layout (version 1)", source);
    }
    l.mode = j.at("mode") == "mask" ? PackMode::kMask : PackMode::kBoundingBox;
    l.width = j.at("width").get<int>();
    l.height = j.at("height").get<int>();
    for (const auto& s : j.at("cameras")) l.cameras.emplace_back(s.at(0).get<int>(), s.at(1).get<int>());
    for (const auto& r : j.at("regions")) {
      Region region;
      region.camera = r.at("camera").get<int>();
      const auto& b = r.at("box");
      region.box = cv::Rect(b.at(0).get<int>(), b.at(1).get<int>(), b.at(2).get<int>(), b.at(3).get<int>());
      region.packed_x = r.at("packed_x").get<int>();
      region.packed_y = r.at("packed_y").get<int>();
      l.regions.push_back(region);
    }
  } catch (const nlohmann::json::exception& e) {
    ThrowInputError("{}: broken layout: {}", source, e.what());
  }
  // Every region must lie inside its camera and the packed image.
  for (const Region& r : l.regions) {
    LFD_REQUIRE(r.camera >= 0 && r.camera < static_cast<int>(l.cameras.size()), "{}: region of unknown camera {}",
                source, r.camera);
    const cv::Size s = l.cameras[static_cast<size_t>(r.camera)];
    LFD_REQUIRE(r.box.x >= 0 && r.box.y >= 0 && r.box.width > 0 && r.box.height > 0 && r.box.x + r.box.width <= s.width &&
                    r.box.y + r.box.height <= s.height && r.packed_x >= 0 && r.packed_y >= 0 &&
                    r.packed_y + r.box.width <= l.height && r.packed_x + r.box.height <= l.width,
                "{}: region of camera {} does not fit its camera or the packed frame", source, r.camera);
  }
  return l;
}

}  // namespace lfd
