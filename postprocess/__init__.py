"""Post-processing for blastsph output: HDF5 readers (`h5io`) and plots (`plot_particles`)."""
