import { DEFAULT_ALPHA, DEFAULT_EXPONENT } from './constants';

export type DeformationMethod = 'idw' | 'mls';

export interface DeformationParams {
  /** 'idw': IDW in 3D for all components (paper eq. 1). 'mls': rigid MLS in the plane (eqs. 2–6), IDW for z. */
  method: DeformationMethod;
  /** IDW exponent t ≥ 1. */
  exponent: number;
  /** MLS weight exponent α > 0: mᵢ = 1/|pᵢ − v|^{2α}. */
  alpha: number;
  /** Maximum influence radius in metres (localised Shepard weights, Franke & Nielson), or null for global weights. */
  influenceRadius: number | null;
  /** Compose the deformation from K small steps so that the horizontal map is one-to-one (docs/deformation.md
   *  §Fold-free). Absent or false: the plain one-step deformation. */
  preventFolds?: boolean;
}

export const DEFAULT_PARAMS: DeformationParams = {
  method: 'idw',
  exponent: DEFAULT_EXPONENT,
  alpha: DEFAULT_ALPHA,
  influenceRadius: null,
  preventFolds: false,
};
