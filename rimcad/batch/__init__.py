"""rimcad batch: many people's hands, built, checked and simulated on Dask."""
