#pragma once
// Names of the per-particle attributes that several layers share (models read what the thermal
// stage writes; io writes every attribute to the cache under these names).
namespace molten {

inline constexpr const char* kTemperature = "temperature";     ///< K
inline constexpr const char* kMeltFraction = "melt_fraction";  ///< 1 molten ... 0 frozen (latent heat left / L)
inline constexpr const char* kEnthalpyResidual = "enthalpy_residual";  ///< J/kg lost to float rounding of T, f
inline constexpr const char* kState = "state";                 ///< 0 molten, 1 solid (static)
inline constexpr const char* kViscosity = "viscosity";         ///< Pa s
inline constexpr const char* kYieldStress = "yield_stress";    ///< Pa
inline constexpr const char* kDensity = "density";             ///< kg/m^3 (SPH: summation density)
inline constexpr const char* kInlet = "inlet";                 ///< 1: moved by its vent at the exit velocity (inflow zone)

}  // namespace molten
