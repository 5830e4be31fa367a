/** The text of `berann --help` and `berann <command> --help`. docs/cli.md says the same at more length. */

export const MAIN_HELP = `berann — interactive local terrain deformation, on the command line

usage:
  berann info <dem> [--json]
  berann export <dem> --project <file.json> --out <file> [options]
  berann <command> --help
  berann --version

commands:
  info     describe a DEM: size, data type, CRS, extent, elevation range, voids
  export   deform a DEM with a project's handles and write a GLB, a displacement GeoTIFF or a deformed DEM

DEMs: GeoTIFF (.tif), SRTM (.hgt), ESRI ASCII grid (.asc, with a .prj beside it), Terrarium / Terrain-RGB tiles (.png).
Exit status: 0 done, 1 the work failed (bad file, …), 2 bad command line.
Set BERANN_DEBUG=1 to see stack traces, BERANN_REPORT_RSS=1 to print the peak memory at exit.
`;

export const INFO_HELP = `usage: berann info <dem> [--json]

Describes a DEM: size, data type, CRS, extent, elevation range of the valid cells and the number of void cells.

options:
  --json               print one JSON object on stdout instead of text
  --encoding <e>       tile PNGs: terrarium or terrainrgb (default: from the file name)
  --tile <z/x/y>       tile PNGs: the tile's address (default: from the file name, e.g. …_10_906_404.png)
  -h, --help           this help
`;

export const EXPORT_HELP = `usage: berann export <dem> --project <file.json> --out <file> [options]

Deforms the DEM with the project's handles (docs/project-format.md), bends it as the project's bending section
says (docs/bending.md; glb and dem only, the displacement GeoTIFF is the local deformation alone) and writes the
result. A warning on stderr says when the result folds over itself (see --prevent-folds), and (with Prevent
folds or --report) when a handle misses its target by more than a grid cell.

options:
  --project <file>     the project file (required)
  --out <file>         the output file (required); never an input file; written only when complete, then an
                       existing file is replaced atomically and keeps its permissions
  --format <f>         glb (textured mesh), displacement (GeoTIFF dx, dy, dz) or dem (deformed DEM GeoTIFF);
                       default: dem for a .tif/.tiff output, glb otherwise
  --level <n>          pyramid level to export: 0 full resolution (default), each level halves it
  --fill-voids         fill ALL void (nodata) cells, also those that reach the DEM's edge (a nodata collar);
                       without it only voids enclosed by data are filled (unless the project's dem.fillVoids
                       is true) and edge voids stay holes in the GLB and nodata in the GeoTIFFs
  --texture <image>    GLB: drape a PNG or JPEG image over the terrain
  --tile-vertices <n>  GLB: at most n vertices per mesh primitive (e.g. 65535 for 16-bit indices)
  --encoding <e>       tile PNGs: terrarium or terrainrgb (default: from the file name)
  --tile <z/x/y>       tile PNGs: the tile's address (default: from the file name)
  --threads <n>        deform on n threads (default: all cores where the deformation is large enough to
                       repay starting them, else one); the result does not depend on it
  --window-rows <n>    stream a GeoTIFF's displacement or dem export by windows of about n rows into a tiled
                       GeoTIFF, whatever its size (a DEM beyond 4096² cells always streams, in windows of 512
                       rows); streaming leaves every void empty
  --no-bending         ignore the project's bending section: export the unbent model
  --prevent-folds      compose the deformation from small steps and untangle what they still fold, so the
                       terrain does not fold (where two handles swap places some folds can remain; the
                       project's deformation.preventFolds, turned on for this export); slower
  --report <file>      also write a JSON report: folded area, largest displacement, each handle's residual,
                       phase timings (docs/cli.md); never over an input file
  --quiet              no progress on stderr
  -h, --help           this help
`;
