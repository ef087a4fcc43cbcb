#pragma once
// Small raster drawing for the pictures the CLI writes (occupancy overlays, filmstrips):
// RGB images (height x width x 3), nothing more than lines, boxes and curves.
#include <array>
#include <cstdint>
#include <vector>

#include "laxray/io/image_io.hpp"

namespace laxray {

using Rgb = std::array<uint8_t, 3>;

// grey image of a depth map, near = bright; 0 (missing) = black
Image8 depth_to_image(const std::vector<float>& depth, int width, int height);
// blend a non-negative map (height x width) over an image as yellow, scaled to its maximum
void overlay_heat(Image8& image, const std::vector<double>& map);
// stack images vertically (same width) / horizontally (same height), separated by `gap` pixels
Image8 stack_vertical(const std::vector<Image8>& parts, int gap = 0);
Image8 stack_horizontal(const std::vector<Image8>& parts, int gap = 0);
// a strip of `height` rows plotting curves over the columns (one value per column), each
// scaled by the largest value of all curves
Image8 plot_strip(int width, int height, const std::vector<std::vector<double>>& curves,
                  const std::vector<Rgb>& colors);
void draw_line(Image8& image, double x0, double y0, double x1, double y1, Rgb color,
               int thickness = 1);
void fill_rect(Image8& image, int u0, int v0, int u1, int v1, Rgb color);

}  // namespace laxray
