"""The figures: their registry (`registry`: names, inputs, captions; the Snakefile reads it
without matplotlib), the stage that draws one (`stage`) and the drawing functions by kind
(`kinematics`, `stresses`, `theory`, `studies`, with `common`): each reads only netCDF
results and writes PNG/PDF."""
