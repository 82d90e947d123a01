## Listing A.1 of C. R. Chintakindi, "Minimal Contact Gripper for Silicon Based Medical
## Sensors", MSc thesis, Delft University of Technology, 2025 (Appendix A.4,
## grasp_FC_Linf_vs_L1), transcribed for timing the Python port gam.gws.listing.listing_a1
## side by side in GNU Octave (benchmarks/bench_gws.py --listing). Benchmark input only: gam
## never runs it.
##
## The listing is a script with its inputs on lines 6-16 and figures after line 102. To call it
## in a loop it is wrapped here as a function of those inputs; lines 18-101 are kept as the
## thesis prints them, except:
##   * line 26: r = t_pts(c,:)' - cen (a 3-vector, as Appendix A.2 describes); taken literally,
##     a row minus a column expands to 3x3 (the port makes the same reading);
##   * lines 24, 25, 64: the contact count 4 becomes size(t_pts, 1) (equal for four contacts);
##   * line 102 (fprintf) and the plots of lines 103-134 are left out; eps3 is returned instead.
## Lines 87/90 call convhulln with Octave's default options for 3-D, {"Qt"}, as the port does.
##
## eps = grasp_FC_Linf_vs_L1(t_pts, angle, mu, F_norm, n_rays, normChoice)
##   t_pts (n x 3, m), angle (rad), mu, F_norm (N), n_rays, normChoice ('L1' or 'Linf');
##   eps (1 x 3, N) in the listing's order and labels: 'FxFyFz', 'TxTyTz', 'FzTxTy'.

function eps = grasp_FC_Linf_vs_L1(t_pts, angle, mu, F_norm, n_rays, normChoice)
  nc = size(t_pts, 1);

  %% 3. Centroid & scale
  cen = mean(t_pts, 1)';
  dists = sqrt(sum((t_pts' - cen).^2, 1));
  R = mean(dists);

  %% 4. Build primitive wrench sets
  primitives = cell(nc,1);
  for c = 1:nc
    r = t_pts(c,:)' - cen; % position relative to centroid
    v = -r;
    if norm(v) < 1e-12
      v = [0;0;1];
    end % fallback normal
    h = v / norm(v);
    n1 = h * cos(angle) + [0;0;1] * sin(angle);
    n1 = n1 / norm(n1);
    if abs(n1(3)) < 1
      t1 = cross([0;0;1], n1); t1 = t1 / norm(t1);
      t2 = cross(n1, t1); t2 = t2 / norm(t2);
    else
      t1 = [1;0;0]; t2 = [0;1;0];
    end
    % grasp matrix G_i with centroid & normalization
    G_i = [ eye(3);
           [ 0, -r(3), r(2);
             r(3), 0, -r(1);
             -r(2), r(1), 0 ] / R ];
    % sample friction cone
    thetas = linspace(0, 2*pi, n_rays+1);
    thetas(end) = [];
    Wc = zeros(6, n_rays);
    for j = 1:n_rays
      fdir = n1 + mu * (cos(thetas(j))*t1 + sin(thetas(j))*t2);
      funit = (fdir / norm(fdir)) * F_norm;
      Wc(:,j) = G_i * funit;
    end
    primitives{c} = Wc;
  end

  %% 5. Optional suction wrench
  suction = zeros(6,1);
  suction(3) = F_norm;

  %% 6. Assemble overall wrench set Wset
  if strcmp(normChoice, 'Linf')
    Wset = primitives{1};
    for c = 2:nc
      Wset = minkSum(Wset, primitives{c});
    end
    Wset = minkSum(Wset, suction);
  else % 'L1'
    allW = [primitives{:}, suction];
    U = unique(allW.', 'rows', 'stable');
    Wset = U.';
  end

  %% 7. epsilon of the 3D subspaces
  subspaces = { [1,2,3], [4,5,6], [5,6,3] };
  eps = zeros(1, numel(subspaces));
  for k = 1:numel(subspaces)
    idx = subspaces{k};
    W3 = Wset(idx, :);
    % compute in 3D via convhulln
    P = W3.';
    if size(P,1) >= 4
      try
        K = convhulln(P);
      catch
        P = P + 1e-12 * randn(size(P));
        K = convhulln(P);
      end
      dmin = inf(size(K,1),1);
      for f = 1:size(K,1)
        tri = P(K(f,:), :);
        normal_f = cross(tri(2,:)-tri(1,:), tri(3,:)-tri(1,:));
        dmin(f) = abs(dot(normal_f, tri(1,:))) / norm(normal_f);
      end
      eps3 = min(dmin);
    else
      eps3 = 0;
    end
    eps(k) = eps3;
  end
end

%% Minkowski-sum function
function R = minkSum(A, B)
  [~,nA] = size(A);
  [~,nB] = size(B);
  R = zeros(size(A,1), nA*nB);
  id = 1;
  for i = 1:nA
    for j = 1:nB
      R(:,id) = A(:,i) + B(:,j);
      id = id + 1;
    end
  end
end
