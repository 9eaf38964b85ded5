# The documentation site: `make docs` (scripts/build_docs.py) builds it into build/site/
# from README.md (the home page) and docs/*.md, with MkDocs from the Debian package.
site_name: Capsule
site_description: An elastic capsule in Stokes flow (Dupont et al., Phys. Fluids 2015)
theme:
  name: mkdocs
  navigation_depth: 3
use_directory_urls: false
markdown_extensions:
  - tables
  - toc:
      permalink: false
nav:
  - Home: index.md
  - User guide:
      - Running Capsule: user_guide.md
      - Scene keys: scene_keys.md
      - Choosing the model (plan): plan.md
      - Motions and spheroids: motion.md
      - A red cell in shear: red_cell.md
      - Membrane laws (files, capsule law): laws.md
      - Pictures (render): render.md
      - Robustness (exit codes, resume, faults): robustness.md
  - Methods:
      - The equations as implemented: methods.md
      - Membrane: membrane.md
      - Thin shell: shell.md
      - Time integration: time_integration.md
      - Linearly implicit schemes: implicit.md
      - Euler's stable step (Eq. 19): stability.md
      - Curved P2 elements: accuracy.md
      - Viscosity contrast: viscosity_contrast.md
      - Stress-free shape and prestress: prestress.md
      - Bending of a membrane (Helfrich): bending.md
      - A plane wall (Blake's image): plane_wall.md
      - The fluid over two surfaces: two_surfaces.md
  - Validation:
      - References and measured match: validation.md
      - Wrinkles (Figs. 7-10, Sec. V): wrinkles.md
  - Performance:
      - Speed against accuracy: performance.md
      - Measurements: speed.md
      - Fast far field (treecode): far_field.md
      - RKC's default tolerance: time_tolerance.md
      - The shell under MPI: shell_mpi.md
  - Contributors:
      - Architecture: architecture.md
