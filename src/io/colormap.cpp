#include "asperity/io/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "asperity/core/errors.h"
#include "asperity/core/stats.h"
#include "core/parallel.h"

namespace asperity {
namespace {

using Table = std::array<std::array<double, 3>, 9>;

// Samples of matplotlib's maps at t = 0, 1/8, ..., 1 (sRGB, 0-255).
constexpr Table kViridis = {{{68, 1, 84},
                             {71, 44, 122},
                             {59, 81, 139},
                             {44, 113, 142},
                             {33, 144, 141},
                             {39, 173, 129},
                             {92, 200, 99},
                             {170, 220, 50},
                             {253, 231, 37}}};
constexpr Table kMagma = {{{0, 0, 4},
                           {28, 16, 68},
                           {79, 18, 123},
                           {129, 37, 129},
                           {181, 54, 122},
                           {229, 80, 100},
                           {251, 135, 97},
                           {254, 194, 135},
                           {252, 253, 191}}};
constexpr Table kInferno = {{{0, 0, 4},
                             {31, 12, 72},
                             {85, 15, 109},
                             {136, 34, 106},
                             {186, 54, 85},
                             {227, 89, 51},
                             {249, 140, 10},
                             {249, 201, 50},
                             {252, 255, 164}}};
constexpr Table kPlasma = {{{13, 8, 135},
                            {75, 3, 161},
                            {125, 3, 168},
                            {168, 34, 150},
                            {203, 70, 121},
                            {229, 107, 93},
                            {248, 148, 65},
                            {253, 195, 40},
                            {240, 249, 33}}};
constexpr Table kCividis = {{{0, 34, 78},
                             {18, 53, 112},
                             {59, 73, 108},
                             {87, 93, 109},
                             {112, 113, 115},
                             {138, 134, 120},
                             {166, 157, 117},
                             {196, 181, 107},
                             {231, 206, 88}}};
constexpr Table kGray = {{{0, 0, 0},
                          {31.875, 31.875, 31.875},
                          {63.75, 63.75, 63.75},
                          {95.625, 95.625, 95.625},
                          {127.5, 127.5, 127.5},
                          {159.375, 159.375, 159.375},
                          {191.25, 191.25, 191.25},
                          {223.125, 223.125, 223.125},
                          {255, 255, 255}}};

constexpr std::array<std::pair<std::string_view, Colormap>, 6> kNames = {{
    {"viridis", Colormap::Viridis},
    {"magma", Colormap::Magma},
    {"inferno", Colormap::Inferno},
    {"plasma", Colormap::Plasma},
    {"cividis", Colormap::Cividis},
    {"gray", Colormap::Gray},
}};

const Table& table_of(Colormap map) {
  switch (map) {
    case Colormap::Magma:
      return kMagma;
    case Colormap::Inferno:
      return kInferno;
    case Colormap::Plasma:
      return kPlasma;
    case Colormap::Cividis:
      return kCividis;
    case Colormap::Gray:
      return kGray;
    case Colormap::Viridis:
      break;
  }
  return kViridis;
}

}  // namespace

std::span<const std::pair<std::string_view, Colormap>> colormap_names() {
  return kNames;
}

Colormap parse_colormap(std::string_view name) {
  std::string list;
  for (const auto& [n, map] : kNames) {
    if (n == name) return map;
    list += (list.empty() ? "" : ", ") + std::string(n);
  }
  throw InvalidInput("unknown colour map '" + std::string(name) + "'; valid: " + list);
}

Rgb map_colour(double t, Colormap map) {
  const Table& table = table_of(map);
  t = t > 0 ? std::min(t, 1.0) : 0.0;  // also maps NaN to 0
  const double x = t * 8;
  const auto k = std::min<size_t>(static_cast<size_t>(x), 7);
  const double f = x - static_cast<double>(k);
  Rgb out;
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<uint8_t>(std::lround(table[k][c] + f * (table[k + 1][c] - table[k][c])));
  return out;
}

void validate(const ColorOptions& o) {
  if (!(o.low_percentile >= 0 && o.low_percentile < o.high_percentile && o.high_percentile <= 100))
    throw InvalidInput("colorize: need 0 <= low_percentile < high_percentile <= 100");
  bool known = false;
  for (const auto& [name, map] : kNames) known |= map == o.map;
  if (!known) throw InvalidInput("colorize: unknown colour map");
}

std::pair<double, double> colour_range(std::span<const double> values, const ColorOptions& o) {
  validate(o);
  // percentile() leaves the non-finite values out.
  return {percentile(values, o.low_percentile), percentile(values, o.high_percentile)};
}

std::vector<Rgb> colorize(std::span<const double> values, const ColorOptions& o) {
  // Named copies, not a structured binding: a lambda capturing one needs Clang 16.
  const std::pair<double, double> range = colour_range(values, o);
  const double lo = range.first, hi = range.second;
  std::vector<Rgb> out(values.size());
  detail::parallel_for(detail::Threads{}, static_cast<int64_t>(values.size()), [&](int64_t i) {
    out[i] =
        !std::isfinite(values[i])
            ? kNonFiniteColour
            : map_colour(hi > lo ? std::clamp((values[i] - lo) / (hi - lo), 0.0, 1.0) : 0.0, o.map);
  });
  return out;
}

std::vector<Rgb> label_colours(std::span<const int32_t> labels) {
  std::vector<Rgb> out;
  out.reserve(labels.size());
  for (const int32_t j : labels) {
    if (j < 0) {
      out.push_back({0, 0, 0});
      continue;
    }
    uint64_t z = static_cast<uint64_t>(j) * 0x9e3779b97f4a7c15ULL + 0x1234567ULL;
    z = (z ^ (z >> 29)) * 0xbf58476d1ce4e5b9ULL;
    out.push_back({static_cast<uint8_t>(64 + (z & 0xbf)),
                   static_cast<uint8_t>(64 + ((z >> 8) & 0xbf)),
                   static_cast<uint8_t>(64 + ((z >> 16) & 0xbf))});
  }
  return out;
}

}  // namespace asperity
