"""The drawing functions of the figures, by kind (chuteflow.figure_registry names them;
chuteflow.figures runs them): each reads only netCDF results and writes PNG/PDF."""
import matplotlib

matplotlib.use("Agg")   # before any pyplot import: files only, no display
