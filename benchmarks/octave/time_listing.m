## Times grasp_FC_Linf_vs_L1 (Listing A.1 of C. R. Chintakindi, "Minimal Contact Gripper for
## Silicon Based Medical Sensors", MSc thesis, TU Delft, 2025, transcribed in this folder) per
## call on the grasps of in_file, inside one running Octave, so start-up is not counted.
## Called by benchmarks/bench_gws.py --listing.
##
## time_listing(in_file, out_file, mu, F_norm, n_rays, normChoice, repeat)
##   in_file: one grasp per row, [x1 y1 z1 ... xn yn zn angle] (m, rad), full precision text.
##   out_file: line 1 = best-of-repeat seconds per call; then one row of the three eps (N)
##   per grasp, %.17g.

function time_listing(in_file, out_file, mu, F_norm, n_rays, normChoice, repeat)
  G = dlmread(in_file);
  N = rows(G);
  nc = (columns(G) - 1) / 3;
  pts = cell(N, 1);
  for i = 1:N
    pts{i} = reshape(G(i, 1:3*nc), 3, nc)';
  end
  ang = G(:, end);
  eps = zeros(N, 3);
  grasp_FC_Linf_vs_L1(pts{1}, ang(1), mu, F_norm, n_rays, normChoice);  % parse and load once
  best = inf;
  for rep = 1:repeat
    t0 = tic;
    for i = 1:N
      eps(i, :) = grasp_FC_Linf_vs_L1(pts{i}, ang(i), mu, F_norm, n_rays, normChoice);
    end
    best = min(best, toc(t0) / N);
  end
  fid = fopen(out_file, 'w');
  fprintf(fid, '%.17g\n', best);
  fprintf(fid, '%.17g %.17g %.17g\n', eps.');
  fclose(fid);
end
