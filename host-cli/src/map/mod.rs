//! From a map to a mission grid (`nartplan grid`): the search area and its
//! no-fly zones read from GeoJSON or a QGroundControl `.plan`
//! ([`area`]), placed in a local tangent plane and rasterised into valid
//! cells ([`raster`]), and a POC from point features ([`poc`]).
//!
//! Geometry comes from georust: `geojson` parses the files, `geo` checks the
//! polygons (`Validation`) and answers point-in-polygon (`Contains`,
//! `Intersects`); the WGS84 frame is the core's [`nartplan_core::geo`].

pub mod area;
pub mod poc;
pub mod raster;
