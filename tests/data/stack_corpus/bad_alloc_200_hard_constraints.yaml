robot: centauro
dt: 0.001
backend: default
levels: [[contacts], [pelvis], [com, posture]]
damping: {2: 0.001}
constraints:
  - joint_limits
  - velocity_limits
  - support_polygon
  - many_0
  - many_1
  - many_2
  - many_3
  - many_4
  - many_5
  - many_6
  - many_7
  - many_8
  - many_9
  - many_10
  - many_11
  - many_12
  - many_13
  - many_14
  - many_15
  - many_16
  - many_17
  - many_18
  - many_19
  - many_20
  - many_21
  - many_22
  - many_23
  - many_24
  - many_25
  - many_26
  - many_27
  - many_28
  - many_29
  - many_30
  - many_31
  - many_32
  - many_33
  - many_34
  - many_35
  - many_36
  - many_37
  - many_38
  - many_39
  - many_87
  - many_2829
  - many_2830
  - many_2831
  - many_2832
  - many_2833
  - many_2834
  - many_2835
  - many_2836
  - many_2837
  - many_2838
  - many_2839
  - many_2840
  - many_2841
  - many_2842
  - many_2843
  - many_2844
  - many_2845
  - many_2846
  - many_2847
  - many_2848
  - many_2849
  - many_2850
  - many_2851
  - many_2852
  - many_2853
  - many_2854
  - many_2855
  - many_2856
  - many_2857
  - many_2858
  - many_2859
  - many_2860
  - many_2861
  - many_2862
  - many_2863
  - many_2864
  - many_2865
  - many_2866
  - many_2867
  - many_2868
  - many_2869
  - many_2870
  - many_2871
  - many_2872
  - many_2873
  - many_2874
  - many_2875
  - many_2876
  - many_2877
  - many_2878
  - many_2879
  - many_2880
  - many_2881
  - many_2882
  - many_2883
  - many_2884
  - many_2885
  - many_2886
  - many_2887
  - many_2888
  - many_2889
  - many_2890
  - many_2891
  - many_2892
  - many_2893
  - many_2894
  - many_2895
  - many_2896
  - many_2897
  - many_2898
  - many_2899
  - many_2900
  - many_2901
  - many_2902
  - many_2903
  - many_2904
  - many_2905
  - many_2906
  - many_2907
  - many_2908
  - many_2909
  - many_2910
  - many_2911
  - many_2912
  - many_2913
  - many_2914
  - many_2915
  - many_2916
  - many_2917
  - many_2918
  - many_2919
  - many_2920
  - many_2921
  - many_2922
  - many_2923
  - many_2924
  - many_2925
  - many_2926
  - many_2927
  - many_2928
  - many_2929
  - many_2930
  - many_2931
  - many_2932
  - many_2933
  - many_2934
  - many_2935
  - many_2936
  - many_2937
  - many_2938
  - many_2939
  - many_2940
  - many_2941
  - many_2942
  - many_2943
  - many_2944
  - many_2945
  - many_2946
  - many_2947
  - many_2948
  - many_2949
  - many_2950
  - many_2951
  - many_2952
  - many_2953
  - many_2954
  - many_2955
  - many_2956
  - many_2957
  - many_2958
  - many_2959
  - many_2960
  - many_2961
  - many_2962
  - many_2963
  - many_2964
  - many_2965
  - many_2966
  - many_2967
  - many_2968
  - many_2969
  - many_2970
  - many_2971
  - many_2972
  - many_2973
  - many_2974
  - many_2975
  - many_2976
  - many_2977
  - many_2978
  - many_2979
  - many_2980
  - many_2981
  - many_2982
  - many_2983
  - many_2984
  - many_2985
  - many_2986
  - many_2987
  - many_2988
  - many_2989
  - many_2990
  - many_2991
  - many_2992
  - many_2993
  - many_2994
  - many_2995
  - many_2996
  - many_2997
  - many_2998
  - many_2999
tasks:
  contacts: {type: Contact, gain: 50.0}
  pelvis: {type: Pelvis, indices: [2, 3, 4, 5], gain: 10.0}
  com: {type: CoM, indices: [0, 1], gain: 10.0, weight: 10.0}
  posture: {type: Posture, gain: 2.0}
  joint_limits: {type: JointPositionLimits, gain: 20.0}
  velocity_limits: {type: JointVelocityLimits}
  support_polygon: {type: CoMSupportPolygon, margin: 0.1, gain: 20.0}
  many_0: {type: JointVelocityLimits}
  many_1: {type: JointVelocityLimits}
  many_2: {type: JointVelocityLimits}
  many_3: {type: JointVelocityLimits}
  many_4: {type: JointVelocityLimits}
  many_5: {type: JointVelocityLimits}
  many_6: {type: JointVelocityLimits}
  many_7: {type: JointVelocityLimits}
  many_8: {type: JointVelocityLimits}
  many_9: {type: JointVelocityLimits}
  many_10: {type: JointVelocityLimits}
  many_11: {type: JointVelocityLimits}
  many_12: {type: JointVelocityLimits}
  many_13: {type: JointVelocityLimits}
  many_14: {type: JointVelocityLimits}
  many_15: {type: JointVelocityLimits}
  many_16: {type: JointVelocityLimits}
  many_17: {type: JointVelocityLimits}
  many_18: {type: JointVelocityLimits}
  many_19: {type: JointVelocityLimits}
  many_20: {type: JointVelocityLimits}
  many_21: {type: JointVelocityLimits}
  many_22: {type: JointVelocityLimits}
  many_23: {type: JointVelocityLimits}
  many_24: {type: JointVelocityLimits}
  many_25: {type: JointVelocityLimits}
  many_26: {type: JointVelocityLimits}
  many_27: {type: JointVelocityLimits}
  many_28: {type: JointVelocityLimits}
  many_29: {type: JointVelocityLimits}
  many_30: {type: JointVelocityLimits}
  many_31: {type: JointVelocityLimits}
  many_32: {type: JointVelocityLimits}
  many_33: {type: JointVelocityLimits}
  many_34: {type: JointVelocityLimits}
  many_35: {type: JointVelocityLimits}
  many_36: {type: JointVelocityLimits}
  many_37: {type: JointVelocityLimits}
  many_38: {type: JointVelocityLimits}
  many_39: {type: JointVelocityLimits}
  many_87: {type: JointVelocityLimits}
  many_2829: {type: JointVelocityLimits}
  many_2830: {type: JointVelocityLimits}
  many_2831: {type: JointVelocityLimits}
  many_2832: {type: JointVelocityLimits}
  many_2833: {type: JointVelocityLimits}
  many_2834: {type: JointVelocityLimits}
  many_2835: {type: JointVelocityLimits}
  many_2836: {type: JointVelocityLimits}
  many_2837: {type: JointVelocityLimits}
  many_2838: {type: JointVelocityLimits}
  many_2839: {type: JointVelocityLimits}
  many_2840: {type: JointVelocityLimits}
  many_2841: {type: JointVelocityLimits}
  many_2842: {type: JointVelocityLimits}
  many_2843: {type: JointVelocityLimits}
  many_2844: {type: JointVelocityLimits}
  many_2845: {type: JointVelocityLimits}
  many_2846: {type: JointVelocityLimits}
  many_2847: {type: JointVelocityLimits}
  many_2848: {type: JointVelocityLimits}
  many_2849: {type: JointVelocityLimits}
  many_2850: {type: JointVelocityLimits}
  many_2851: {type: JointVelocityLimits}
  many_2852: {type: JointVelocityLimits}
  many_2853: {type: JointVelocityLimits}
  many_2854: {type: JointVelocityLimits}
  many_2855: {type: JointVelocityLimits}
  many_2856: {type: JointVelocityLimits}
  many_2857: {type: JointVelocityLimits}
  many_2858: {type: JointVelocityLimits}
  many_2859: {type: JointVelocityLimits}
  many_2860: {type: JointVelocityLimits}
  many_2861: {type: JointVelocityLimits}
  many_2862: {type: JointVelocityLimits}
  many_2863: {type: JointVelocityLimits}
  many_2864: {type: JointVelocityLimits}
  many_2865: {type: JointVelocityLimits}
  many_2866: {type: JointVelocityLimits}
  many_2867: {type: JointVelocityLimits}
  many_2868: {type: JointVelocityLimits}
  many_2869: {type: JointVelocityLimits}
  many_2870: {type: JointVelocityLimits}
  many_2871: {type: JointVelocityLimits}
  many_2872: {type: JointVelocityLimits}
  many_2873: {type: JointVelocityLimits}
  many_2874: {type: JointVelocityLimits}
  many_2875: {type: JointVelocityLimits}
  many_2876: {type: JointVelocityLimits}
  many_2877: {type: JointVelocityLimits}
  many_2878: {type: JointVelocityLimits}
  many_2879: {type: JointVelocityLimits}
  many_2880: {type: JointVelocityLimits}
  many_2881: {type: JointVelocityLimits}
  many_2882: {type: JointVelocityLimits}
  many_2883: {type: JointVelocityLimits}
  many_2884: {type: JointVelocityLimits}
  many_2885: {type: JointVelocityLimits}
  many_2886: {type: JointVelocityLimits}
  many_2887: {type: JointVelocityLimits}
  many_2888: {type: JointVelocityLimits}
  many_2889: {type: JointVelocityLimits}
  many_2890: {type: JointVelocityLimits}
  many_2891: {type: JointVelocityLimits}
  many_2892: {type: JointVelocityLimits}
  many_2893: {type: JointVelocityLimits}
  many_2894: {type: JointVelocityLimits}
  many_2895: {type: JointVelocityLimits}
  many_2896: {type: JointVelocityLimits}
  many_2897: {type: JointVelocityLimits}
  many_2898: {type: JointVelocityLimits}
  many_2899: {type: JointVelocityLimits}
  many_2900: {type: JointVelocityLimits}
  many_2901: {type: JointVelocityLimits}
  many_2902: {type: JointVelocityLimits}
  many_2903: {type: JointVelocityLimits}
  many_2904: {type: JointVelocityLimits}
  many_2905: {type: JointVelocityLimits}
  many_2906: {type: JointVelocityLimits}
  many_2907: {type: JointVelocityLimits}
  many_2908: {type: JointVelocityLimits}
  many_2909: {type: JointVelocityLimits}
  many_2910: {type: JointVelocityLimits}
  many_2911: {type: JointVelocityLimits}
  many_2912: {type: JointVelocityLimits}
  many_2913: {type: JointVelocityLimits}
  many_2914: {type: JointVelocityLimits}
  many_2915: {type: JointVelocityLimits}
  many_2916: {type: JointVelocityLimits}
  many_2917: {type: JointVelocityLimits}
  many_2918: {type: JointVelocityLimits}
  many_2919: {type: JointVelocityLimits}
  many_2920: {type: JointVelocityLimits}
  many_2921: {type: JointVelocityLimits}
  many_2922: {type: JointVelocityLimits}
  many_2923: {type: JointVelocityLimits}
  many_2924: {type: JointVelocityLimits}
  many_2925: {type: JointVelocityLimits}
  many_2926: {type: JointVelocityLimits}
  many_2927: {type: JointVelocityLimits}
  many_2928: {type: JointVelocityLimits}
  many_2929: {type: JointVelocityLimits}
  many_2930: {type: JointVelocityLimits}
  many_2931: {type: JointVelocityLimits}
  many_2932: {type: JointVelocityLimits}
  many_2933: {type: JointVelocityLimits}
  many_2934: {type: JointVelocityLimits}
  many_2935: {type: JointVelocityLimits}
  many_2936: {type: JointVelocityLimits}
  many_2937: {type: JointVelocityLimits}
  many_2938: {type: JointVelocityLimits}
  many_2939: {type: JointVelocityLimits}
  many_2940: {type: JointVelocityLimits}
  many_2941: {type: JointVelocityLimits}
  many_2942: {type: JointVelocityLimits}
  many_2943: {type: JointVelocityLimits}
  many_2944: {type: JointVelocityLimits}
  many_2945: {type: JointVelocityLimits}
  many_2946: {type: JointVelocityLimits}
  many_2947: {type: JointVelocityLimits}
  many_2948: {type: JointVelocityLimits}
  many_2949: {type: JointVelocityLimits}
  many_2950: {type: JointVelocityLimits}
  many_2951: {type: JointVelocityLimits}
  many_2952: {type: JointVelocityLimits}
  many_2953: {type: JointVelocityLimits}
  many_2954: {type: JointVelocityLimits}
  many_2955: {type: JointVelocityLimits}
  many_2956: {type: JointVelocityLimits}
  many_2957: {type: JointVelocityLimits}
  many_2958: {type: JointVelocityLimits}
  many_2959: {type: JointVelocityLimits}
  many_2960: {type: JointVelocityLimits}
  many_2961: {type: JointVelocityLimits}
  many_2962: {type: JointVelocityLimits}
  many_2963: {type: JointVelocityLimits}
  many_2964: {type: JointVelocityLimits}
  many_2965: {type: JointVelocityLimits}
  many_2966: {type: JointVelocityLimits}
  many_2967: {type: JointVelocityLimits}
  many_2968: {type: JointVelocityLimits}
  many_2969: {type: JointVelocityLimits}
  many_2970: {type: JointVelocityLimits}
  many_2971: {type: JointVelocityLimits}
  many_2972: {type: JointVelocityLimits}
  many_2973: {type: JointVelocityLimits}
  many_2974: {type: JointVelocityLimits}
  many_2975: {type: JointVelocityLimits}
  many_2976: {type: JointVelocityLimits}
  many_2977: {type: JointVelocityLimits}
  many_2978: {type: JointVelocityLimits}
  many_2979: {type: JointVelocityLimits}
  many_2980: {type: JointVelocityLimits}
  many_2981: {type: JointVelocityLimits}
  many_2982: {type: JointVelocityLimits}
  many_2983: {type: JointVelocityLimits}
  many_2984: {type: JointVelocityLimits}
  many_2985: {type: JointVelocityLimits}
  many_2986: {type: JointVelocityLimits}
  many_2987: {type: JointVelocityLimits}
  many_2988: {type: JointVelocityLimits}
  many_2989: {type: JointVelocityLimits}
  many_2990: {type: JointVelocityLimits}
  many_2991: {type: JointVelocityLimits}
  many_2992: {type: JointVelocityLimits}
  many_2993: {type: JointVelocityLimits}
  many_2994: {type: JointVelocityLimits}
  many_2995: {type: JointVelocityLimits}
  many_2996: {type: JointVelocityLimits}
  many_2997: {type: JointVelocityLimits}
  many_2998: {type: JointVelocityLimits}
  many_2999: {type: JointVelocityLimits}
