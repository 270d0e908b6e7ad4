robot: centauro
dt: 0.001
backend: default
levels:
  - [many_262, many_263, many_264, many_265, many_266, many_267, many_268, many_269, many_270, many_271, many_272, many_273, many_274, many_275, many_276, many_277, many_278, many_279, many_280, many_281, many_282, many_283, many_284, many_285, many_286, many_287, many_288, many_289, many_290, many_291, many_292, many_293, many_294, many_295, many_296, many_297, many_298, many_299]
  - [many_262]
  - [many_263]
  - [many_264]
  - [many_265]
  - [many_266]
  - [many_267]
  - [many_268]
  - [many_269]
  - [many_270]
  - [many_271]
  - [many_272]
  - [many_273]
  - [many_274]
  - [many_275]
  - [many_276]
  - [many_277]
  - [many_278]
  - [many_279]
  - [many_280]
  - [many_281]
  - [many_282]
  - [many_283]
  - [many_284]
  - [many_285]
  - [many_286]
  - [many_287]
  - [many_288]
  - [many_289]
  - [many_290]
  - [many_291]
  - [many_292]
  - [many_293]
  - [many_294]
  - [many_295]
  - [many_296]
  - [many_297]
  - [many_298]
  - [many_299]
  - [many_300]
  - [many_301]
  - [many_999]
damping: {2: {step_limit: 1.5}}
tasks:
  many_262: {type: Frame}
  many_263: {type: Frame}
  many_264: {type: Frame}
  many_265: {type: Frame}
  many_266: {type: Frame}
  many_267: {type: Frame}
  many_268: {type: Frame}
  many_269: {type: Frame}
  many_270: {type: Frame}
  many_271: {type: Frame}
  many_272: {type: Frame}
  many_273: {type: Frame}
  many_274: {type: Frame}
  many_275: {type: Frame}
  many_276: {type: Frame}
  many_277: {type: Frame}
  many_278: {type: Frame}
  many_279: {type: Frame}
  many_280: {type: Frame}
  many_281: {type: Frame}
  many_282: {type: Frame}
  many_283: {type: Frame}
  many_284: {type: Frame}
  many_285: {type: Frame}
  many_286: {type: Frame}
  many_287: {type: Frame}
  many_288: {type: Frame}
  many_289: {type: Frame}
  many_290: {type: Frame}
  many_291: {type: Frame}
  many_292: {type: Frame}
  many_293: {type: Frame}
  many_294: {type: Frame}
  many_295: {type: Frame}
  many_296: {type: Frame}
  many_297: {type: Frame}
  many_298: {type: Frame}
  many_299: {type: Frame}
  many_300: {type: Frame}
  many_301: {type: Frame}
  many_999: {type: Frame}
