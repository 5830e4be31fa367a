/** Progressive bending, fg/bg exaggeration and horizon curvature; see docs/bending.md. */
export type { Bending, BendingCurvePoint, BendingExtent, BendingFrame } from './types';
export { angleCurve, bendingAngle, evalAngle } from './curve';
export { axisVector, bendingFrame, directionFromView, extentLength, MIN_LENGTH } from './frame';
export { bendingTable, compileBending, isFlatBending, sampleBase, slopesOf, DEFAULT_TABLE_SAMPLES, TABLE_COLUMNS, type BendingTable } from './table';
export { applyBending, applyBendingRowsInto, bendJacobian, bendPoint, localCoordinates } from './bend';
export { unbendDirection, unbendPoint } from './unbend';
export { BENDING_PRESETS, type BendingPresetName } from './presets';
export { bendingSchema, bendingProblems, DEFAULT_BENDING, MAX_BENDING_ANGLE, MAX_CURVE_POINTS, MAX_EXAGGERATION, MIN_EXAGGERATION } from './schema';
export { bendingUniforms, type BendingUniforms } from './gpu';
