# For conda users. pyproject.toml is the source of truth for dependencies;
# this mirrors it (conda for the scientific stack, pip for the rest).
name: footsee
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - numpy>=1.26
  - scipy>=1.11
  - numba>=0.60
  - pandas>=2.1
  - matplotlib>=3.8
  - ipywidgets>=8.1
  - ipython>=8
  - pyvista>=0.43
  - emcee>=3.1
  - scikit-learn>=1.4  # the learned label stage (footsee.learned)
  - scikit-image>=0.22  # the test and experiments extras (reference Hu moments)
  - tqdm>=4.66
  - imageio>=2.31  # the test extra (reads the written MP4 back)
  - imageio-ffmpeg>=0.4.9
  - pillow>=10
  - dask>=2024.1
  - distributed>=2024.1  # footsee sweep
  - pyserial>=3.5
  - pyzmq>=25  # the experiments extra (benchmarks/bench_transport.py)
  - pytest>=8
  - pytest-xdist>=3.5
  - hypothesis>=6.100
  - pytables>=3.9  # the data extra (the SpeedPP2DS HDF5 files)
  - ipykernel>=6.29
  - pip
  - pip:
      - dtaidistance>=2.3
      - nbmake>=1.5
      - voila>=0.5
      - playwright>=1.40
      - jiku-data>=0.1.16
      - aeon>=1.0  # the experiments extra (the MiniRocket candidate of the learned label stage)
      - -e .
