#!/usr/bin/python3
"""Opens hitchhike's NetCDF outputs with xarray, turning every warning into an error.

Usage: cf_xarray_check.py HITCHHIKE_BINARY WORK_DIR
Checks that the value file decodes CF time, coordinates and variables, and that the synth flow
file (the layout `plan` reads) does too.
"""
import os
import subprocess
import sys
import warnings

warnings.simplefilter("error")
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

binary, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
flow = os.path.join(work, "flow.nc")
value = os.path.join(work, "value.nc")
subprocess.run([binary, "synth", "flow", "--kind", "uniform", "--u-mps", "0.3",
                "--region", "-0.5,-0.5,0.5,0.5", "--hours", "12", "--out", flow], check=True)
subprocess.run([binary, "plan", "--currents", flow, "--target", "0.2,0.1",
                "--target-radius-km", "5", "--u-max", "0.5", "--start", "2024-01-01T00:00:00Z",
                "--horizon-hours", "12", "--out", value], check=True, stdout=subprocess.DEVNULL)

with xr.open_dataset(flow) as ds:
    assert ds["u"].attrs["standard_name"] == "eastward_sea_water_velocity"
    assert ds["time"].dtype.kind == "M", ds["time"].dtype
    assert float(ds["u"].isel(time=0, lat=3, lon=4)) == np.float32(0.3)

with xr.open_dataset(value) as ds:
    assert set(["value", "ttr_s", "obstacle"]) <= set(ds.data_vars), list(ds.data_vars)
    assert ds["time"].dtype.kind == "M", ds["time"].dtype
    assert str(ds["time"].values[0]).startswith("2024-01-01T00:00:00"), ds["time"].values[0]
    assert ds["value"].dims == ("time", "lat", "lon"), ds["value"].dims
    assert ds["lat"].attrs["units"] == "degrees_north"
    assert ds["lon"].attrs["units"] == "degrees_east"
    assert ds["value"].attrs["units"] == "s"
    for key in ["target_lon_deg", "target_lat_deg", "target_radius_m", "u_max_mps", "scheme",
                "horizon_s", "creation_time"]:
        assert key in ds.attrs, key
    ttr = ds["ttr_s"].isel(time=0).values
    assert np.isfinite(ttr).any() and np.isnan(ttr).any()
    # TTR at the target centre is 0 and grows away from it.
    at = ds["ttr_s"].isel(time=0).sel(lon=0.2, lat=0.1, method="nearest")
    assert float(at) == 0.0, float(at)
print("xarray: opened flow and value files without warnings")
