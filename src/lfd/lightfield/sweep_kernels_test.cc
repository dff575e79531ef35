#include "lfd/lightfield/sweep_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "lfd/lightfield/ray_search.h"

namespace lfd {
namespace {

// Cameras of different sizes (odd ones too) with random luminance, census codes and colour.
struct RandomImages {
  std::vector<uint8_t> gray, bgr;
  std::vector<uint64_t> census;
  SweepImages images;
  explicit RandomImages(std::mt19937* rng) {
    const int sizes[][2] = {{37, 29}, {64, 48}, {2, 2}, {51, 3}};
    int64_t texels = 0;
    for (const auto& s : sizes) {
      SweepImages::Camera c;
      c.width = s[0];
      c.height = s[1];
      c.scale = 0.5f;
      c.gray_offset = c.census_offset = static_cast<int32_t>(texels);
      c.bgr_offset = static_cast<int32_t>(3 * texels);
      images.cameras.push_back(c);
      texels += static_cast<int64_t>(s[0]) * s[1];
    }
    gray.resize(static_cast<size_t>(texels) + kSweepImagePadding);
    bgr.resize(static_cast<size_t>(3 * texels) + kSweepImagePadding);
    census.resize(static_cast<size_t>(texels));
    for (auto& g : gray) g = static_cast<uint8_t>((*rng)());
    for (auto& b : bgr) b = static_cast<uint8_t>((*rng)());
    for (auto& c : census) c = (static_cast<uint64_t>((*rng)()) << 32 | (*rng)()) & 0xffffffffffffULL;
    images.gray = gray.data();
    images.bgr = bgr.data();
    images.census = census.data();
  }
};

// Lanes whose candidates fall inside, across the edges of and outside their cameras, behind
// them (z ≤ 0), with weight 0, and with cameras missing.
// With `radial`, half the lanes radial (a third term s·c); otherwise every lane straight (the
// kernels' shortcut without s·c).
void RandomLanes(std::mt19937* rng, const SweepImages& images, int slots, bool radial_lanes, SweepLanes* lanes) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  lanes->slots = slots;
  lanes->straight = true;
  for (int l = 0; l < kSweepLanes; ++l) {
    lanes->Clear(l);
    lanes->t[l] = unit(*rng);
    for (int s = 0; s < slots; ++s) {
      if (unit(*rng) < 0.1f) continue;  // no camera
      const int camera = static_cast<int>((*rng)() % images.cameras.size());
      const SweepImages::Camera& c = images.cameras[static_cast<size_t>(camera)];
      // Level-0 pixels: twice the level's size (scale ½), a little beyond it on each side.
      const float z = unit(*rng) < 0.05f ? -1.0f : 0.5f + unit(*rng);
      const float a[3] = {(unit(*rng) * 1.2f - 0.1f) * 2 * c.width * z, (unit(*rng) * 1.2f - 0.1f) * 2 * c.height * z, z};
      const float b[3] = {unit(*rng) * 4 - 2, unit(*rng) * 4 - 2, unit(*rng) * 0.2f - 0.1f};
      const float radial[3] = {unit(*rng) * 0.02f - 0.01f, unit(*rng) * 0.02f - 0.01f, unit(*rng) * 0.001f};
      lanes->Set(l, s, camera, unit(*rng) < 0.05f ? 0.0f : unit(*rng), a, b, radial_lanes && l % 2 ? radial : nullptr);
    }
    lanes->s[l] = radial_lanes && l % 2 ? unit(*rng) * 100 - 50 : 0.0f;
  }
}

// A lane's inputs, for a failure message to replay from.
std::string DescribeLane(const SweepLanes& lanes, const SweepImages& images, int lane) {
  const float t = lanes.t[lane], r = lanes.s[lane];
  std::string out = "t = " + std::to_string(t) + ", s = " + std::to_string(r);
  for (int s = 0; s < lanes.slots; ++s) {
    const float px = lanes.ax[s][lane] + t * lanes.bx[s][lane] + r * lanes.cx[s][lane];
    const float py = lanes.ay[s][lane] + t * lanes.by[s][lane] + r * lanes.cy[s][lane];
    const float pz = lanes.az[s][lane] + t * lanes.bz[s][lane] + r * lanes.cz[s][lane];
    const float scale = images.cameras[static_cast<size_t>(lanes.camera[s][lane])].scale;
    out += "; slot " + std::to_string(s) + ": camera " + std::to_string(lanes.camera[s][lane]) + " weight " +
           std::to_string(lanes.weight[s][lane]) + " at (" + std::to_string(px / pz * scale - 0.5f) + ", " +
           std::to_string(py / pz * scale - 0.5f) + ") z " + std::to_string(pz);
  }
  return out;
}

std::vector<SweepIsa> Available() {
  std::vector<SweepIsa> isas = {SweepIsa::kPortable};
  if (BestSweepIsa() >= SweepIsa::kAvx2) isas.push_back(SweepIsa::kAvx2);
  if (BestSweepIsa() >= SweepIsa::kAvx512) isas.push_back(SweepIsa::kAvx512);
  return isas;
}

TEST(SweepKernels, EveryInstructionSetGivesTheSameCostsAndColoursToTheBit) {
  std::mt19937 rng(11);
  const RandomImages random(&rng);
  SweepImages full = random.images;  // the colour kernel reads level 0: scale 1
  for (auto& c : full.cameras) c.scale = 1.0f;
  const SweepCostTables tables(1.0, 10.0, 1.0, 16.0);
  int finite = 0, coloured = 0;
  for (int trial = 0; trial < 400; ++trial) {
    SweepLanes lanes;
    RandomLanes(&rng, random.images, 2 + trial % 7, /*radial_lanes=*/trial % 2 == 0, &lanes);
    ASSERT_EQ(lanes.straight, trial % 2 == 1);
    SweepLanesLayout layout, full_layout;
    layout.Fill(lanes, random.images);
    full_layout.Fill(lanes, full);
    const uint32_t active = trial % 5 == 0 ? static_cast<uint32_t>(rng()) & 0xffff : 0xffff;
    float reference[kSweepLanes];
    uint8_t reference_bgr[3 * kSweepLanes];
    for (int l = 0; l < kSweepLanes; ++l) reference[l] = -1.0f;
    std::memset(reference_bgr, 7, sizeof reference_bgr);
    SweepCosts(SweepIsa::kPortable, lanes, layout, random.images, tables, active, reference);
    SweepColours(SweepIsa::kPortable, lanes, full_layout, full, active, reference_bgr);
    for (int l = 0; l < kSweepLanes; ++l) {
      if (!(active >> l & 1)) continue;
      finite += std::isfinite(reference[l]);
      coloured += reference_bgr[3 * l] + reference_bgr[3 * l + 1] + reference_bgr[3 * l + 2] > 0;
    }
    for (SweepIsa isa : Available()) {
      float cost[kSweepLanes];
      uint8_t bgr[3 * kSweepLanes];
      for (int l = 0; l < kSweepLanes; ++l) cost[l] = -1.0f;
      std::memset(bgr, 7, sizeof bgr);
      SweepCosts(isa, lanes, layout, random.images, tables, active, cost);
      SweepColours(isa, lanes, full_layout, full, active, bgr);
      for (int l = 0; l < kSweepLanes; ++l) {
        ASSERT_EQ(std::memcmp(&cost[l], &reference[l], sizeof(float)), 0)
            << SweepIsaName(isa) << " trial " << trial << " lane " << l << ": " << cost[l] << " vs " << reference[l]
            << "; " << DescribeLane(lanes, random.images, l);
        ASSERT_EQ(std::memcmp(bgr + 3 * l, reference_bgr + 3 * l, 3), 0)
            << SweepIsaName(isa) << " colour, trial " << trial << " lane " << l << "; " << DescribeLane(lanes, full, l);
      }
    }
  }
  // The trials reach both outcomes.
  EXPECT_GT(finite, 2000);
  EXPECT_GT(coloured, 2000);
}

TEST(SweepKernels, EveryInstructionSetLoadsTheSameLanesToTheBit) {
  std::mt19937 rng(5);
  const RandomImages random(&rng);
  std::uniform_real_distribution<float> real(-100.0f, 100.0f);
  const int cameras = static_cast<int>(random.images.cameras.size());
  std::vector<float> projections(static_cast<size_t>(12 * cameras));
  for (auto& p : projections) p = real(rng);
  for (int trial = 0; trial < 300; ++trial) {
    // Arrays padded by 16 like a plan's; a third of the blocks share one camera per slot, a
    // third change from one camera to another within the block (AVX-512's two shortcuts).
    std::vector<float> origin[4], step[4];
    std::vector<uint8_t> camera[kSweepMaxCameras], weight[kSweepMaxCameras];
    for (int c = 0; c < 4; ++c) {
      for (auto* v : {&origin[c], &step[c]}) {
        v->resize(2 * kSweepLanes);
        for (auto& x : *v) x = real(rng);
      }
    }
    const bool shared = trial % 3 == 0, two = trial % 3 == 1;
    for (int k = 0; k < kSweepMaxCameras; ++k) {
      camera[k].resize(2 * kSweepLanes);
      weight[k].resize(2 * kSweepLanes);
      const int one = static_cast<int>(rng() % cameras), other = static_cast<int>(rng() % cameras);
      const size_t change = rng() % kSweepLanes;
      for (size_t l = 0; l < camera[k].size(); ++l) {
        const int c = shared ? one : two ? (l < change ? one : other) : static_cast<int>(rng() % cameras);
        camera[k][l] = static_cast<uint8_t>(c);
      }
      for (auto& w : weight[k]) w = static_cast<uint8_t>(rng() % 4 == 0 ? 0 : rng() % 256);
    }
    SweepRayBlock block;
    for (int c = 0; c < 4; ++c) {
      block.origin[c] = origin[c].data();
      block.step[c] = step[c].data();
    }
    for (int k = 0; k < kSweepMaxCameras; ++k) {
      block.camera[k] = camera[k].data();
      block.weight[k] = weight[k].data();
    }
    block.count = 1 + trial % kSweepLanes;
    const int slots = 2 + trial % 7;
    SweepLanes reference, lanes;
    SweepLanesLayout reference_layout, layout;
    std::vector<float> centres(static_cast<size_t>(3 * cameras));
    for (auto& c : centres) c = real(rng);
    const float* radial = trial % 2 ? centres.data() : nullptr;
    SweepLoadRays(SweepIsa::kPortable, block, slots, projections.data(), random.images, &reference, &reference_layout,
                  radial);
    for (SweepIsa isa : Available()) {
      SweepLoadRays(isa, block, slots, projections.data(), random.images, &lanes, &layout, radial);
      ASSERT_EQ(lanes.slots, slots);
      for (int s = 0; s < slots; ++s) {
        for (int l = 0; l < kSweepLanes; ++l) {
          ASSERT_EQ(lanes.weight[s][l], reference.weight[s][l]) << SweepIsaName(isa) << " trial " << trial;
          if (l >= block.count) continue;  // weight 0: the rest is never read
          const float* got[] = {&lanes.ax[s][l], &lanes.ay[s][l], &lanes.az[s][l], &lanes.bx[s][l], &lanes.by[s][l],
                                &lanes.bz[s][l], &lanes.cx[s][l], &lanes.cy[s][l], &lanes.cz[s][l],
                                &layout.scale[s][l]};
          const float* want[] = {&reference.ax[s][l], &reference.ay[s][l], &reference.az[s][l], &reference.bx[s][l],
                                 &reference.by[s][l], &reference.bz[s][l], &reference.cx[s][l], &reference.cy[s][l],
                                 &reference.cz[s][l], &reference_layout.scale[s][l]};
          for (size_t q = 0; q < std::size(got); ++q) {
            ASSERT_EQ(std::memcmp(got[q], want[q], sizeof(float)), 0)
                << SweepIsaName(isa) << " trial " << trial << " slot " << s << " lane " << l << " field " << q;
          }
          ASSERT_EQ(lanes.camera[s][l], reference.camera[s][l]);
          ASSERT_EQ(layout.gray_offset[s][l], reference_layout.gray_offset[s][l]);
          ASSERT_EQ(layout.census_offset[s][l], reference_layout.census_offset[s][l]);
          ASSERT_EQ(layout.bgr_offset[s][l], reference_layout.bgr_offset[s][l]);
          ASSERT_EQ(layout.width[s][l], reference_layout.width[s][l]);
          ASSERT_EQ(layout.height[s][l], reference_layout.height[s][l]);
        }
      }
    }
  }
}

TEST(SweepKernels, SetSweepIsaRefusesWhatTheProcessorLacksAndRestores) {
  const SweepIsa before = ActiveSweepIsa();
  EXPECT_EQ(SetSweepIsa(SweepIsa::kPortable), before);
  EXPECT_EQ(ActiveSweepIsa(), SweepIsa::kPortable);
  SetSweepIsa(before);
  EXPECT_EQ(ActiveSweepIsa(), before);
  if (BestSweepIsa() < SweepIsa::kAvx512) {
    EXPECT_ANY_THROW(SetSweepIsa(SweepIsa::kAvx512));
  }
}

// RaySearch against the rule written out: the first minimum over the ranges' union, then (with
// the walk) up to two moves to a better neighbour.
TEST(RaySearch, FindsTheFirstMinimumAndWalksAtMostTwice) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 2000; ++trial) {
    const int planes = 4 + static_cast<int>(rng() % 60);
    std::vector<float> cost(static_cast<size_t>(planes));
    for (auto& c : cost) c = rng() % 9 == 0 ? RaySearch::kNoCost : static_cast<float>(rng() % 20);
    int lo[4], hi[4];
    const int ranges = 1 + static_cast<int>(rng() % 4);
    for (int q = 0; q < ranges; ++q) {
      const int centre = static_cast<int>(rng() % planes), r = static_cast<int>(rng() % 4);
      lo[q] = std::max(0, centre - r);
      hi[q] = std::min(planes - 1, centre + r);
    }
    for (int a = 1; a < ranges; ++a)
      for (int b = a; b > 0 && lo[b - 1] > lo[b]; --b) std::swap(lo[b - 1], lo[b]), std::swap(hi[b - 1], hi[b]);
    const bool walk = trial % 2;
    RaySearch search;
    search.Start(lo, hi, ranges, planes, walk);
    std::vector<int> tried(static_cast<size_t>(planes), 0);
    for (int k; (k = search.Next()) >= 0;) {
      ++tried[static_cast<size_t>(k)];
      search.Report(cost[static_cast<size_t>(k)]);
    }
    // The rule.
    int best = -1;
    float best_cost = RaySearch::kNoCost;
    for (int k = 0; k < planes; ++k) {
      bool in = false;
      for (int q = 0; q < ranges; ++q) in |= k >= lo[q] && k <= hi[q];
      if (in && cost[static_cast<size_t>(k)] < best_cost) best_cost = cost[static_cast<size_t>(k)], best = k;
    }
    if (best < 0) best = (lo[0] + hi[0]) / 2;
    if (walk) {
      auto at = [&](int k) { return k < 0 || k >= planes ? RaySearch::kNoCost : cost[static_cast<size_t>(k)]; };
      float below = at(best - 1), above = at(best + 1);
      for (int moves = 0; moves < 2 && (below < best_cost || above < best_cost); ++moves) {
        if (below < above) {
          above = best_cost, best_cost = below, --best, below = at(best - 1);
        } else {
          below = best_cost, best_cost = above, ++best, above = at(best + 1);
        }
      }
      EXPECT_EQ(search.below(), below) << trial;
      EXPECT_EQ(search.above(), above) << trial;
      // The walk evaluates a neighbour only where the ranges left its cost unknown: at most the
      // two neighbours and one plane per move beyond the ranges' planes.
      int in_ranges = 0, evaluations = 0;
      for (int k = 0; k < planes; ++k) {
        bool in = false;
        for (int q = 0; q < ranges; ++q) in |= k >= lo[q] && k <= hi[q];
        in_ranges += in;
        evaluations += tried[static_cast<size_t>(k)];
      }
      EXPECT_LE(evaluations, in_ranges + 4) << "trial " << trial;
    }
    ASSERT_EQ(search.best(), best) << "trial " << trial;
    ASSERT_EQ(search.cost(), best_cost) << "trial " << trial;
    if (!walk) {
      for (int k = 0; k < planes; ++k) EXPECT_LE(tried[static_cast<size_t>(k)], 1) << "plane " << k << " tried twice";
      // The best's neighbours where the ranges tried them (level 0's interpolation needs them).
      for (const auto& [value, k] : {std::pair{search.below(), best - 1}, std::pair{search.above(), best + 1}}) {
        const bool was_tried = k >= 0 && k < planes && tried[static_cast<size_t>(k)];
        if (std::isnan(value)) continue;
        ASSERT_TRUE(was_tried) << "trial " << trial;
        EXPECT_EQ(value, cost[static_cast<size_t>(k)]) << "trial " << trial;
      }
      const bool contiguous = best > 0 && best + 1 < planes && tried[static_cast<size_t>(best - 1)] &&
                              tried[static_cast<size_t>(best + 1)] && ranges == 1;
      if (contiguous) EXPECT_FALSE(std::isnan(search.below()) || std::isnan(search.above())) << "trial " << trial;
    }
  }
}

// WalkLanes and RangeLanes give every lane what RaySearch gives its ray, on random costs: walk
// levels' candidates (single planes at least two apart, some equal) and searched levels' ranges.
TEST(RaySearch, LanesSearchLikeOneRaySearchPerRay) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 400; ++trial) {
    const int planes = 8 + static_cast<int>(rng() % 120);
    std::vector<std::vector<float>> cost(WalkLanes::kLanes, std::vector<float>(static_cast<size_t>(planes)));
    for (auto& c : cost) {
      for (auto& v : c) v = rng() % 7 == 0 ? RaySearch::kNoCost : static_cast<float>(rng() % 12);
    }
    auto evaluate = [&](const int* plane, uint32_t active, float* out) {
      for (int l = 0; l < WalkLanes::kLanes; ++l) {
        if (active >> l & 1) out[l] = cost[static_cast<size_t>(l)][static_cast<size_t>(plane[l])];
      }
    };
    const uint32_t lanes = trial % 5 == 0 ? 0xffffu : static_cast<uint32_t>(rng() & 0xffff);
    const bool walk = trial % 2 == 0;
    WalkLanes walks;
    RangeLanes ranges;
    RaySearch reference[WalkLanes::kLanes];
    for (int l = 0; l < WalkLanes::kLanes; ++l) {
      int lo[4], hi[4];
      const int n = 1 + static_cast<int>(rng() % 4);
      if (walk) {  // sorted single planes, two or more apart or equal
        int k = static_cast<int>(rng() % 4);
        for (int q = 0; q < n; ++q) {
          lo[q] = hi[q] = std::min(k, planes - 1);
          k += rng() % 3 == 0 ? 0 : 2 + static_cast<int>(rng() % 6);
        }
        walks.Set(l, lo, n);
      } else {
        for (int q = 0; q < n; ++q) {
          const int centre = static_cast<int>(rng() % planes), r = static_cast<int>(rng() % 5);
          lo[q] = std::max(0, centre - r);
          hi[q] = std::min(planes - 1, centre + r);
        }
        for (int a = 1; a < n; ++a)
          for (int b = a; b > 0 && lo[b - 1] > lo[b]; --b) std::swap(lo[b - 1], lo[b]), std::swap(hi[b - 1], hi[b]);
        ranges.Set(l, lo, hi, n);
      }
      reference[l].Start(lo, hi, n, planes, walk);
      for (int k; (k = reference[l].Next()) >= 0;) reference[l].Report(cost[static_cast<size_t>(l)][static_cast<size_t>(k)]);
    }
    if (walk) {
      walks.Run(lanes, planes, evaluate);
    } else {
      ranges.Run(lanes, evaluate);
    }
    for (int l = 0; l < WalkLanes::kLanes; ++l) {
      if (!(lanes >> l & 1)) continue;
      const RaySearch& want = reference[l];
      if (walk) {
        ASSERT_EQ(walks.best(l), want.best()) << "trial " << trial << " lane " << l;
        ASSERT_EQ(walks.cost(l), want.cost()) << "trial " << trial << " lane " << l;
        ASSERT_EQ(walks.below(l), want.below()) << "trial " << trial << " lane " << l;
        ASSERT_EQ(walks.above(l), want.above()) << "trial " << trial << " lane " << l;
      } else {
        ASSERT_EQ(ranges.best(l), want.best()) << "trial " << trial << " lane " << l;
        ASSERT_EQ(ranges.cost(l), want.cost()) << "trial " << trial << " lane " << l;
      }
    }
  }
}

// With no finite cost the best is the middle of the first range as given, not of the first
// merged interval (level 1's edge ranges overlap wherever the coarse depths are close).
TEST(RaySearch, NoFiniteCostTakesTheMiddleOfTheFirstRangeAsGiven) {
  const int lo[] = {0, 0, 26}, hi[] = {1, 5, 30};
  RaySearch search;
  search.Start(lo, hi, 3, 32, /*walk=*/false);
  for (int k; (k = search.Next()) >= 0;) search.Report(RaySearch::kNoCost);
  EXPECT_EQ(search.best(), 0);
  RangeLanes lanes;
  lanes.Set(3, lo, hi, 3);
  lanes.Run(1u << 3, [](const int*, uint32_t active, float* cost) {
    for (int l = 0; l < RangeLanes::kLanes; ++l) {
      if (active >> l & 1) cost[l] = RangeLanes::kNoCost;
    }
  });
  EXPECT_EQ(lanes.best(3), 0);
}

// A walk whose ranges already tried the best's neighbours evaluates nothing more.
TEST(RaySearch, TheWalkDoesNotEvaluateNeighboursTheRangesTried) {
  const float v[] = {6, 5, 4, 1, 4, 5, 6};
  const int lo = 0, hi = 6;
  RaySearch search;
  search.Start(&lo, &hi, 1, 7, /*walk=*/true);
  int evaluations = 0;
  for (int k; (k = search.Next()) >= 0; ++evaluations) search.Report(v[k]);
  EXPECT_EQ(evaluations, 7);
  EXPECT_EQ(search.best(), 3);
  EXPECT_EQ(search.below(), 4.0f);
  EXPECT_EQ(search.above(), 4.0f);
}

// The margin against the rule written out for one full range (the coarsest level's search):
// the local minima (below the next plane, at most the one before; the range's ends count), the
// lowest more than `apart` planes from the best, less the best's cost.
TEST(RaySearch, MarginIsTheSecondMinimumApartFromTheBest) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3000; ++trial) {
    const int planes = 3 + static_cast<int>(rng() % 40);
    std::vector<float> cost(static_cast<size_t>(planes));
    for (auto& c : cost) c = static_cast<float>(rng() % (trial % 3 == 0 ? 3 : 30));
    const int lo = 0, hi = planes - 1;
    RaySearch search;
    search.Start(&lo, &hi, 1, planes, false, /*minima=*/true);
    for (int k; (k = search.Next()) >= 0;) search.Report(cost[static_cast<size_t>(k)]);
    const int best = search.best();
    float second = RaySearch::kNoCost;
    for (int k = 0; k < planes; ++k) {
      const float c = cost[static_cast<size_t>(k)];
      const bool below_next = k == planes - 1 || c < cost[static_cast<size_t>(k + 1)];
      const bool at_most_before = k == 0 || c <= cost[static_cast<size_t>(k - 1)];
      if (below_next && at_most_before && std::abs(k - best) > 2) second = std::min(second, c);
    }
    const float want = second == RaySearch::kNoCost ? RaySearch::kNoCost : second - search.cost();
    ASSERT_EQ(search.margin(), want) << "trial " << trial;
  }
  // One clear minimum: no margin to speak of; two equal ones far apart: none at all.
  const float one[] = {5, 4, 3, 1, 3, 4, 5}, two[] = {1, 4, 5, 5, 4, 1, 6};
  const int lo = 0, hi = 6;
  for (const float* c : {one, two}) {
    RaySearch search;
    search.Start(&lo, &hi, 1, 7, false, true);
    for (int k; (k = search.Next()) >= 0;) search.Report(c[k]);
    EXPECT_EQ(search.margin(), c == one ? RaySearch::kNoCost : 0.0f);
  }
  // Overlapping ranges go on as one: falling costs have one minimum, at the end.
  const float falling[] = {10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0};
  const int los[] = {0, 3}, his[] = {5, 10};
  RaySearch overlapping;
  overlapping.Start(los, his, 2, 11, false, true);
  for (int k; (k = overlapping.Next()) >= 0;) overlapping.Report(falling[k]);
  EXPECT_EQ(overlapping.best(), 10);
  EXPECT_EQ(overlapping.margin(), RaySearch::kNoCost);
  EXPECT_EQ(overlapping.below(), 1.0f);
  EXPECT_TRUE(std::isnan(overlapping.above()));
  // No finite cost anywhere: the middle plane, its neighbours unknown.
  RaySearch blind;
  blind.Start(&lo, &hi, 1, 7, false, true);
  for (int k; (k = blind.Next()) >= 0;) blind.Report(RaySearch::kNoCost);
  EXPECT_EQ(blind.best(), 3);
  EXPECT_TRUE(std::isnan(blind.below()) && std::isnan(blind.above()));
}

}  // namespace
}  // namespace lfd
