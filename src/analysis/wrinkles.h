// Wrinkle wavelength and amplitude from a capsule's section (Dupont et al. 2015,
// Sec. IV D, Fig. 8): the profile of the mid-surface cut by the plane x = x_c, minus the
// section of its ellipsoid of inertia, against the arc length from the shear plane.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace capsule::analysis
{

/// A closed section profile as a function of arc length: delta_rho = r - r_ellipse
/// (distance from the section's centroid minus that of the inertia ellipsoid's
/// section, along the same ray theta about the centroid), s the arc length of the
/// ellipse section from the ray theta = 0 (the shear plane, +y side) to the point's
/// ray, positive towards +z. (Measured along the ellipse, s is not stretched by the
/// wrinkles' own slope, a second-order difference from the profile's arc length.)
/// Sorted by theta in (-pi, pi].
struct SectionProfile
{
  std::vector<double> theta, s, delta_rho;
  double perimeter = 0;
};

/// Build the profile of the section segments (y0, z0, y1, z1 each; profile_yz.csv) of a
/// shape with inertia semi-axes @p L1, @p L2 (in the shear plane, L1 at angle @p theta
/// from x) and @p L3 (along z). Coincident segment ends are merged.
SectionProfile section_profile(const std::vector<std::array<double, 4>>& segments, double L1,
                               double L2, double L3, double theta);

/// What measure_wrinkles found on one profile.
struct WrinkleMeasure
{
  bool wrinkled = false;             ///< at least 3 alternating extrema above the floor
  std::string reason;                ///< why not wrinkled, or a caution ("" if none)
  std::vector<double> maxima, minima; ///< s of the extrema in the window (refined)
  std::vector<double> gaps;          ///< distances between successive like extrema
  double wavelength = 0;             ///< lambda_w: mean of gaps
  double wavelength_std = 0;         ///< standard deviation of gaps
  double amplitude = 0;              ///< A: half the rise between the two extrema around s = 0
  double points_per_wavelength = 0;  ///< profile points per lambda_w in the window
};

/// Extrema of delta_rho(s) in |s| <= @p window (in the profile's length unit), found
/// with hysteresis @p floor: an extremum counts only once delta_rho has moved by more
/// than @p floor away from it, so mesh noise below the floor makes no wavelength. Each
/// extremum is refined by the parabola through its three samples. lambda_w = mean of
/// the distances between successive maxima and between successive minima (the paper's
/// definition); A = half the difference between the maximum and minimum that enclose
/// s = 0. Fewer than 3 alternating extrema: not wrinkled. Fewer than 6 points per
/// wavelength: reported in reason (the wavelength is then set by the mesh).
WrinkleMeasure measure_wrinkles(const SectionProfile& p, double window, double floor);

/// The noise floor of a section: the peak-to-peak of delta_rho on the section (@p
/// segments) of a smooth shape of radius @p radius, i.e. the faceting of the flat
/// triangles, that a wrinkle's rise must exceed.
double faceting_floor(const std::vector<std::array<double, 4>>& segments, double radius);

/// The noise floor of the mesh of a run: twice the faceting_floor of a section of the
/// reference mesh (nodes @p x, 3 per node, on a sphere-like surface of equivalent
/// radius @p radius) through its centroid by a plane in general position (a plane of
/// symmetry of the mesh would cut along its edges and see no faceting). Twice: the
/// deformed triangles are larger than the reference ones.
double mesh_noise_floor(const std::vector<double>& x, const std::vector<std::int32_t>& triangles,
                        double radius);

/// Read a profile CSV (header + rows a0,b0,a1,b1). Throws std::runtime_error naming
/// the file on a missing file or a malformed row.
std::vector<std::array<double, 4>> read_profile_csv(const std::string& path);

} // namespace capsule::analysis
