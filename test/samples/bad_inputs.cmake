# The bad inputs of issue 24, fed to every tool: each must fail with a one-line reason naming the file or flag and
# leave no output behind (dss_add_bad_input_test), or, where a run goes on past broken frames, list them.
# docs/reliability.md tabulates them. The inputs are made here, at configure time, from the real test frames.
set(_bad ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs)
file(REMOVE_RECURSE ${_bad})
file(MAKE_DIRECTORY ${_bad})
file(WRITE ${_bad}/empty.pcd "")
file(WRITE ${_bad}/text.pcd "this is not a point cloud\n")
file(WRITE ${_bad}/negative_width.pcd "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                      "WIDTH -5\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS -5\nDATA ascii\n")
file(WRITE ${_bad}/notes.txt "not a frame\n")
file(WRITE ${_bad}/K_skew.txt "525 3 319.5\n0 525 239.5\n0 0 1\n")
file(WRITE ${_bad}/K_huge_f.txt "1e30 0 319.5\n0 1e30 239.5\n0 0 1\n")
set(_tum ${_data}/rgbd_pairs/TUM_depth.png)
set(_b3do ${_data}/sunrgbd/b3do_img_0063)
set(_have_frames FALSE)
if(EXISTS ${_b3do} AND EXISTS ${_tum})
  set(_have_frames TRUE)
  # frame folders that differ from the real b3do_img_0063 (561 x 427) in one file each
  foreach(_v skew huge_f double_size_K many_objects corrupt_jpeg other_aspect)
    file(COPY ${_b3do}/ DESTINATION ${_bad}/frame_${_v})
  endforeach()
  file(WRITE ${_bad}/frame_skew/intrinsics.txt "520.532 4 277.9258\n0 520.7444 215.115\n0 0 1\n")
  file(WRITE ${_bad}/frame_huge_f/intrinsics.txt "1e30 0 277.9258\n0 1e30 215.115\n0 0 1\n")
  # the intrinsics of a depth image twice the size (the depth was downsampled, K was not)
  file(WRITE ${_bad}/frame_double_size_K/intrinsics.txt "1041.064 0 555.85\n0 1041.489 430.23\n0 0 1\n")
  string(REPEAT "{}," 999999 _objects)
  file(WRITE ${_bad}/frame_many_objects/annotation3Dfinal/index.json "{\"objects\": [${_objects}{}]}\n")
  # 48 bytes of garbage in the middle of the JPEG's scan data
  execute_process(COMMAND sh -c "printf '\\377\\324garbage-garbage-garbage-garbage-garbage-garbag' | dd \
of='${_bad}/frame_corrupt_jpeg/image/img_0063.jpg' bs=1 seek=15000 conv=notrunc 2>/dev/null")
  file(COPY ${_data}/sunrgbd/kv2_0000144/image/0000144.jpg DESTINATION ${_bad}/frame_other_aspect/image)
  file(REMOVE ${_bad}/frame_other_aspect/image/img_0063.jpg)
  # a folder of frames, one of them broken: skipped and reported, not the end of the run
  file(COPY ${_b3do} DESTINATION ${_bad}/some_broken)
  file(COPY ${_bad}/frame_skew DESTINATION ${_bad}/some_broken)
endif()

# ---- every tool: input that is not a frame, a non-regular file, flags out of range
foreach(_tool dss_tsdf dss_align dss_3dss dss_demo)
  if(NOT TARGET ${_tool})
    continue()
  endif()
  set(_of "")
  if(_tool STREQUAL "dss_tsdf")
    set(_of OUTPUT_FILE vol.npy)
  endif()
  set(_zero "/dev/zero: not a regular file")
  if(_tool STREQUAL "dss_3dss") # reads folders only
    set(_zero "/dev/zero: not a folder")
  endif()
  dss_add_bad_input_test(NAME ${_tool}.bad.dev_zero TOOL ${_tool} INPUT /dev/zero ${_of} EXPECT "${_zero}")
  dss_add_bad_input_test(NAME ${_tool}.bad.threads_100000 TOOL ${_tool} INPUT ${_bad}/notes.txt ${_of}
                         ARGS --threads 100000 EXPECT "--threads: 100000: expected 0 \\(all\\) or 1 to")
endforeach()

if(TARGET dss_tsdf)
  set(_t dss_tsdf)
  dss_add_bad_input_test(NAME ${_t}.bad.zero_byte_pcd TOOL ${_t} INPUT ${_bad}/empty.pcd OUTPUT_FILE vol.npy
                         EXPECT "empty\\.pcd: ")
  dss_add_bad_input_test(NAME ${_t}.bad.text_pcd TOOL ${_t} INPUT ${_bad}/text.pcd OUTPUT_FILE vol.npy
                         EXPECT "text\\.pcd: ")
  dss_add_bad_input_test(NAME ${_t}.bad.negative_width_pcd TOOL ${_t} INPUT ${_bad}/negative_width.pcd
                         OUTPUT_FILE vol.npy EXPECT "negative_width\\.pcd: .*WIDTH")
  dss_add_bad_input_test(NAME ${_t}.bad.text_file TOOL ${_t} INPUT ${_bad}/notes.txt OUTPUT_FILE vol.npy
                         EXPECT "notes\\.txt: not a SUN RGB-D frame folder")
  foreach(_f "--room-yaw;1e30;--room-yaw: 1e30 is outside" "--room-yaw;nan;--room-yaw: nan is not a finite number"
             "--truncation;inf;--truncation: inf is not a finite number")
    list(GET _f 0 _flag)
    list(GET _f 1 _value)
    list(GET _f 2 _expect)
    dss_add_bad_input_test(NAME ${_t}.bad.flag${_flag}_${_value} TOOL ${_t} INPUT ${_bad}/notes.txt
                           OUTPUT_FILE vol.npy ARGS ${_flag} ${_value} EXPECT "${_expect}")
  endforeach()
  if(_have_frames)
    dss_add_bad_input_test(NAME ${_t}.bad.skew_in_K TOOL ${_t} INPUT ${_bad}/frame_skew OUTPUT_FILE vol.npy
                           EXPECT "intrinsics\\.txt: skew K\\(0,1\\) = 4 is not supported")
    dss_add_bad_input_test(NAME ${_t}.bad.focal_1e30 TOOL ${_t} INPUT ${_bad}/frame_huge_f OUTPUT_FILE vol.npy
                           EXPECT "intrinsics\\.txt: focal length 1e\\+30 outside \\[0\\.1, 10\\] x 561 pixels")
    dss_add_bad_input_test(NAME ${_t}.bad.K_of_another_size TOOL ${_t} INPUT ${_bad}/frame_double_size_K
                           OUTPUT_FILE vol.npy EXPECT "intrinsics\\.txt: principal point \\(555\\.85, 430\\.23\\) outside")
    dss_add_bad_input_test(NAME ${_t}.bad.a_million_objects TOOL ${_t} INPUT ${_bad}/frame_many_objects
                           OUTPUT_FILE vol.npy ARGS --gt-boxes EXPECT "index\\.json: 1000000 objects: more than the limit")
    dss_add_bad_input_test(NAME ${_t}.bad.corrupt_jpeg TOOL ${_t} INPUT ${_bad}/frame_corrupt_jpeg OUTPUT_FILE vol.npy
                           EXPECT "img_0063\\.jpg: corrupt JPEG \\(libjpeg: ")
    dss_add_bad_input_test(NAME ${_t}.bad.colour_of_another_aspect TOOL ${_t} INPUT ${_bad}/frame_other_aspect
                           OUTPUT_FILE vol.npy EXPECT "0000144\\.jpg: colour is 730x530 .*different aspect ratio")
    # the output is checked before the work: a folder that cannot be made fails before any TSDF is computed
    add_test(NAME ${_t}.bad.output_folder_unmakeable
             COMMAND ${_t} --input ${_b3do} --output ${_bad}/notes.txt/sub/vol.npy)
    set_tests_properties(${_t}.bad.output_folder_unmakeable PROPERTIES
                         PASS_REGULAR_EXPRESSION "notes\\.txt/sub: cannot create the folder: Not a directory"
                         FAIL_REGULAR_EXPRESSION "computing")
  endif()
endif()

if(TARGET dss_demo)
  dss_add_bad_input_test(NAME dss_demo.bad.scene_minus_1 TOOL dss_demo ARGS --scene -1
                         EXPECT "--scene: -1 is outside \\[0, ")
  dss_add_bad_input_test(NAME dss_demo.bad.seed_nan TOOL dss_demo ARGS --seed nan EXPECT "--seed: nan is not an integer")
  if(_have_frames)
    dss_add_bad_input_test(NAME dss_demo.bad.skew_in_K TOOL dss_demo INPUT ${_bad}/frame_skew
                           EXPECT "intrinsics\\.txt: skew")
  endif()
endif()

if(TARGET dss_align AND _have_frames)
  set(_t dss_align)
  dss_add_bad_input_test(NAME ${_t}.bad.fx_1e30 TOOL ${_t} INPUT ${_tum} ARGS --fx 1e30 --fy 525 --cx 319.5 --cy 239.5
                         EXPECT "--fx: 1e30 is outside \\[0, 100000\\]")
  dss_add_bad_input_test(NAME ${_t}.bad.fx_nan TOOL ${_t} INPUT ${_tum} ARGS --fx nan --fy 525
                         EXPECT "--fx: nan is not a finite number")
  dss_add_bad_input_test(NAME ${_t}.bad.K_file_with_skew TOOL ${_t} INPUT ${_tum} ARGS --intrinsics ${_bad}/K_skew.txt
                         EXPECT "K_skew\\.txt: skew K\\(0,1\\) = 3")
  dss_add_bad_input_test(NAME ${_t}.bad.K_file_focal_1e30 TOOL ${_t} INPUT ${_tum}
                         ARGS --intrinsics ${_bad}/K_huge_f.txt EXPECT "TUM_depth\\.png \\(intrinsics .*K_huge_f\\.txt\\): focal length 1e\\+30")
  # full-size intrinsics for a depth image of half the size: the principal point lies at its corner
  dss_add_bad_input_test(NAME ${_t}.bad.K_of_another_size TOOL ${_t} INPUT ${_tum}
                         ARGS --fx 1050 --fy 1050 --cx 639 --cy 479
                         EXPECT "principal point \\(639, 479\\) outside the central half of a 640x480 image")
  dss_add_bad_input_test(NAME ${_t}.bad.colour_of_another_aspect TOOL ${_t} INPUT ${_tum}
                         ARGS --fx 525 --fy 525 --cx 319.5 --cy 239.5 --color ${_b3do}/image/img_0063.jpg
                         EXPECT "img_0063\\.jpg: colour is 561x427 but the depth .*TUM_depth\\.png is 640x480")
  dss_add_bad_input_test(NAME ${_t}.bad.corrupt_jpeg TOOL ${_t} INPUT ${_bad}/frame_corrupt_jpeg
                         EXPECT "corrupt JPEG \\(libjpeg: ")
  dss_add_bad_input_test(NAME ${_t}.bad.max_depth_inf TOOL ${_t} INPUT ${_tum} ARGS --max-depth inf
                         EXPECT "--max-depth: inf is not a finite number")
endif()

if(TARGET dss_3dss)
  set(_t dss_3dss)
  dss_add_bad_input_test(NAME ${_t}.bad.room_yaw_1e30 TOOL ${_t} INPUT ${_bad} ARGS --room-yaw 1e30
                         EXPECT "--room-yaw: 1e30 is outside")
  dss_add_bad_input_test(NAME ${_t}.bad.max_proposals_minus_1 TOOL ${_t} INPUT ${_bad} ARGS --max-proposals -1
                         EXPECT "--max-proposals: -1 is outside \\[1, ")
  if(_have_frames)
    # broken frames are skipped and listed (default); --strict stops at the first
    set(_o ${CMAKE_CURRENT_BINARY_DIR}/dss_3dss_some_broken)
    add_test(NAME ${_t}.skips_and_lists_broken_frames
             COMMAND sh -c "rm -rf '${_o}' && $<TARGET_FILE:${_t}> --input '${_bad}/some_broken' --output '${_o}' \
--pictures 0 --evaluate 2>&1 && grep -q 'frame_skew/intrinsics.txt: skew' '${_o}/skipped.txt' && echo skipped-listed")
    set_tests_properties(${_t}.skips_and_lists_broken_frames PROPERTIES PASS_REGULAR_EXPRESSION
                         "skipped 1 of 2 frames.*frame_skew/intrinsics\\.txt: skew.*1 frames of 2, 1 skipped.*skipped-listed")
    dss_add_bad_input_test(NAME ${_t}.bad.strict_stops_at_a_broken_frame TOOL ${_t} INPUT ${_bad}/some_broken
                           ARGS --strict --pictures 0 EXPECT "frame_skew/intrinsics\\.txt: skew")
  endif()
endif()
